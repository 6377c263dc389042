<rts.PhysicalGameState width="6" height="6">
  <terrain>000000000000000000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="5">
    </rts.Player>
    <rts.Player ID="1" resources="5">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Resource" ID="0" player="-1" x="0" y="0" resources="230" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="19" player="1" x="5" y="5" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="20" player="0" x="2" y="2" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="22" player="0" x="0" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="23" player="0" x="2" y="0" resources="0" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
