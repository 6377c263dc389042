<rts.PhysicalGameState width="24" height="24">
  <terrain>000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000000000000000000000000000000000000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000000000000001100000000000</terrain>
  <players>
    <rts.Player ID="0" resources="5">
    </rts.Player>
    <rts.Player ID="1" resources="5">
    </rts.Player>
  </players>
  <units>
    <rts.units.Unit type="Resource" ID="1860020" player="-1" x="0" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860021" player="-1" x="1" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860022" player="-1" x="2" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860023" player="-1" x="3" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860024" player="-1" x="4" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860026" player="-1" x="5" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860027" player="-1" x="6" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="1860030" player="0" x="3" y="2" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860031" player="0" x="1" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860032" player="0" x="5" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860033" player="-1" x="0" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860034" player="-1" x="1" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860035" player="-1" x="2" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860036" player="-1" x="3" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860037" player="-1" x="4" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860038" player="-1" x="5" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860039" player="-1" x="6" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860041" player="-1" x="23" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860042" player="-1" x="22" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860043" player="-1" x="21" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860044" player="-1" x="20" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860045" player="-1" x="19" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860046" player="-1" x="18" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860047" player="-1" x="17" y="0" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="1860048" player="0" x="20" y="2" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860049" player="0" x="18" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860050" player="0" x="22" y="2" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860051" player="-1" x="23" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860052" player="-1" x="22" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860053" player="-1" x="21" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860054" player="-1" x="20" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860055" player="-1" x="19" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860056" player="-1" x="18" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860057" player="-1" x="17" y="23" resources="10" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860059" player="1" x="18" y="21" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="1860060" player="1" x="20" y="21" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860061" player="1" x="22" y="21" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Base" ID="1860062" player="1" x="3" y="21" resources="0" hitpoints="10" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860063" player="1" x="1" y="21" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Worker" ID="1860064" player="1" x="5" y="21" resources="0" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860092" player="-1" x="12" y="11" resources="1" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860093" player="-1" x="11" y="12" resources="1" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860094" player="-1" x="12" y="12" resources="1" hitpoints="1" >
    </rts.units.Unit>
    <rts.units.Unit type="Resource" ID="1860095" player="-1" x="11" y="11" resources="1" hitpoints="1" >
    </rts.units.Unit>
  </units>
</rts.PhysicalGameState>
