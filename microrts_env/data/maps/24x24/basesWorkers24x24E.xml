<rts.PhysicalGameState width="24" height="24">
  <terrain>000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="5">
    </rts.Player>
    <rts.Player ID="1" resources="5">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Resource" ID="16" player="-1" x="0" y="4" resources="25" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="17" player="-1" x="0" y="5" resources="25" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="18" player="-1" x="23" y="18" resources="25" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="19" player="-1" x="23" y="19" resources="25" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="20" player="0" x="2" y="6" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="21" player="1" x="21" y="17" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="22" player="0" x="1" y="5" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="26" player="1" x="22" y="18" resources="0" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
