<rts.PhysicalGameState width="12" height="12">
  <terrain>000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="5">
    </rts.Player>
    <rts.Player ID="1" resources="5">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Resource" ID="16" player="-1" x="6" y="0" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="17" player="-1" x="7" y="0" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="18" player="-1" x="4" y="11" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="19" player="-1" x="5" y="11" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="20" player="0" x="6" y="2" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="21" player="1" x="5" y="9" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="22" player="0" x="6" y="1" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="23" player="1" x="5" y="10" resources="0" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
