<rts.PhysicalGameState width="16" height="16">
  <terrain>0000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="0">
    </rts.Player>
    <rts.Player ID="1" resources="0">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Light" ID="64" player="0" x="2" y="1" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="65" player="0" x="2" y="2" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="66" player="0" x="2" y="3" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="67" player="0" x="2" y="4" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="68" player="0" x="1" y="1" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="69" player="0" x="1" y="2" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="70" player="0" x="1" y="3" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="71" player="0" x="1" y="4" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="72" player="1" x="13" y="11" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="73" player="1" x="13" y="12" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="74" player="1" x="13" y="13" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="75" player="1" x="13" y="14" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="76" player="1" x="14" y="11" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="77" player="1" x="14" y="12" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="78" player="1" x="14" y="13" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="79" player="1" x="14" y="14" resources="0" hitpoints="4" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
