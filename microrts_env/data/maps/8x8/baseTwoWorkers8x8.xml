<rts.PhysicalGameState width="8" height="8">
  <terrain>0000000000000000000000000000000000000000000000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="5">
    </rts.Player>
    <rts.Player ID="1" resources="5">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Base" ID="14" player="0" x="3" y="3" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="15" player="0" x="3" y="0" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="17" player="0" x="0" y="3" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="18" player="1" x="7" y="7" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="19" player="-1" x="0" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
