<rts.PhysicalGameState width="16" height="16">
  <terrain>0000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="0">
    </rts.Player>
    <rts.Player ID="1" resources="0">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Light" ID="104" player="0" x="2" y="1" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="105" player="0" x="2" y="2" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="106" player="0" x="2" y="3" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="107" player="0" x="2" y="4" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="108" player="0" x="1" y="1" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="109" player="0" x="1" y="2" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="110" player="0" x="1" y="3" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="111" player="0" x="1" y="4" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="112" player="0" x="0" y="1" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="113" player="0" x="0" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="114" player="0" x="0" y="3" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="115" player="0" x="0" y="4" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="116" player="1" x="13" y="11" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="117" player="1" x="13" y="12" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="118" player="1" x="13" y="13" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Light" ID="119" player="1" x="13" y="14" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="120" player="1" x="14" y="11" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="121" player="1" x="14" y="12" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="122" player="1" x="14" y="13" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Heavy" ID="123" player="1" x="14" y="14" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="124" player="1" x="15" y="11" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="125" player="1" x="15" y="12" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="126" player="1" x="15" y="13" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Ranged" ID="127" player="1" x="15" y="14" resources="0" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
