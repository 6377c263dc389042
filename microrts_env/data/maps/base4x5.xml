<rts.PhysicalGameState width="4" height="5">
  <terrain>00000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="5">
    </rts.Player>
    <rts.Player ID="1" resources="5">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Resource" ID="4" player="-1" x="0" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="10" player="0" x="0" y="4" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="11" player="0" x="1" y="4" resources="0" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
