<rts.PhysicalGameState width="32" height="32">
  <terrain>0000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000011111000000001111100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000000000001000000000000000000000000000000010000000000000000000000000000000100000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="20">
    </rts.Player>
    <rts.Player ID="1" resources="20">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Resource" ID="8" player="-1" x="30" y="0" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="9" player="-1" x="31" y="0" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="10" player="-1" x="30" y="1" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="11" player="-1" x="31" y="1" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="12" player="-1" x="0" y="30" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="13" player="-1" x="1" y="30" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="14" player="-1" x="0" y="31" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="15" player="-1" x="1" y="31" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="20" player="-1" x="2" y="31" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="21" player="-1" x="0" y="29" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="22" player="-1" x="29" y="0" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="23" player="-1" x="31" y="2" resources="20" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="25" player="0" x="6" y="14" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="26" player="0" x="6" y="12" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="27" player="1" x="25" y="17" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="28" player="1" x="25" y="19" resources="0" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
