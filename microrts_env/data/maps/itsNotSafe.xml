<rts.PhysicalGameState width="15" height="14">
  <terrain>000000010000000000000010000000000000010000000000000010000000000000010000000000000010000000000000010000000000000010000000000000010000000000000010000000000000000000000000000000000000000000000000000000000000000000</terrain>
  <players>
    <rts.Player ID="0" resources="5">
    </rts.Player>
    <rts.Player ID="1" resources="5">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Base" ID="1860096" player="0" x="6" y="2" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="1860097" player="1" x="8" y="2" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860098" player="-1" x="0" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860099" player="-1" x="0" y="1" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860100" player="-1" x="0" y="2" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860101" player="-1" x="0" y="3" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860102" player="-1" x="14" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860103" player="-1" x="14" y="1" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860104" player="-1" x="14" y="2" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860105" player="-1" x="14" y="3" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860106" player="-1" x="6" y="8" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860107" player="-1" x="6" y="9" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860112" player="-1" x="8" y="9" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860113" player="-1" x="8" y="8" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860114" player="1" x="10" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860115" player="0" x="4" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Barracks" ID="2750518" player="0" x="6" y="5" resources="0" hitpoints="4" >
    </rts.units.Unit>
    <rts.units.Unit type="Barracks" ID="2750519" player="1" x="8" y="5" resources="0" hitpoints="4" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
