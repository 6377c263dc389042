// Speed of the Java MicroRTS engine (experiments/commands/bench.py): our default scenario, LightRush vs LightRush, or
// a full game on a map between two AIs of ai.abstraction (e.g. LightRush vs WorkerRush on basesWorkers16x16.xml).
//
// Build and run (the jar is not in this repository; pass its path):
//   javac -cp microrts.jar -d OUT MicroRTSBench.java && java -cp microrts.jar:OUT MicroRTSBench SECONDS [MAP P0 P1]
// Prints one JSON line: {"games_per_s", "cycles_per_s", "cycles": <first game>, "winner": <first game>}.

import ai.abstraction.LightRush;
import ai.abstraction.pathfinding.AStarPathFinding;
import ai.core.AI;
import rts.GameState;
import rts.PhysicalGameState;
import rts.Player;
import rts.PlayerAction;
import rts.units.Unit;
import rts.units.UnitTypeTable;

public class MicroRTSBench {
    static final int MAX_CYCLES = 3000;
    static final int WARMUP_GAMES = 2000;  // JIT warm-up: HotSpot is at its steady rate after ~1,500 games

    /** Scenario.default(): 16x16, no walls; units in list order with ids 0..6, full hp, no resources. */
    static PhysicalGameState scenario(UnitTypeTable utt) {
        PhysicalGameState pgs = new PhysicalGameState(16, 16);  // terrain all TERRAIN_NONE
        pgs.addPlayer(new Player(0, 0));
        pgs.addPlayer(new Player(1, 0));
        // Unit(long ID, player, type, x, y, resources): hp = type.hp (rts/units/Unit.java)
        pgs.addUnit(new Unit(0, 0, utt.getUnitType("Heavy"), 3, 3, 0));
        pgs.addUnit(new Unit(1, 0, utt.getUnitType("Ranged"), 2, 2, 0));
        for (int i = 0; i < 4; i++) pgs.addUnit(new Unit(2 + i, 1, utt.getUnitType("Light"), 13, 10 + i, 0));
        pgs.addUnit(new Unit(6, 1, utt.getUnitType("Base"), 14, 14, 0));
        return pgs;
    }

    /** A fresh AI: ai.abstraction.NAME(utt) (their default pathfinder is AStarPathFinding), or, with no name,
     *  LightRush(utt, new AStarPathFinding()). */
    static AI ai(String name, UnitTypeTable utt) throws Exception {
        if (name == null) return new LightRush(utt, new AStarPathFinding());
        return (AI) Class.forName("ai.abstraction." + name).getConstructor(UnitTypeTable.class).newInstance(utt);
    }

    /** One game from a clone of ``initial`` with fresh AIs, the loop of tests/GameVisualSimulationTest.java;
     *  returns {cycles, winner}. Unit.next_ID starts at the map's next id in every game, as in the trace harness. */
    static int[] play(PhysicalGameState initial, UnitTypeTable utt, String p0, String p1) throws Exception {
        Unit.next_ID = firstFreeId;
        GameState gs = new GameState(initial.clone(), utt);
        AI ai0 = ai(p0, utt);
        AI ai1 = ai(p1, utt);
        boolean gameover = false;
        do {
            PlayerAction pa0 = ai0.getAction(0, gs);
            PlayerAction pa1 = ai1.getAction(1, gs);
            gs.issueSafe(pa0);
            gs.issueSafe(pa1);
            gameover = gs.cycle();
        } while (!gameover && gs.getTime() < MAX_CYCLES);
        return new int[]{gs.getTime(), gs.winner()};
    }

    static long firstFreeId;

    public static void main(String[] args) throws Exception {
        double seconds = args.length > 0 ? Double.parseDouble(args[0]) : 5.0;
        UnitTypeTable utt = new UnitTypeTable(UnitTypeTable.VERSION_ORIGINAL,
                UnitTypeTable.MOVE_CONFLICT_RESOLUTION_CANCEL_BOTH);
        String p0 = null, p1 = null;
        PhysicalGameState initial;
        if (args.length > 3) {
            Unit.next_ID = 0;
            initial = PhysicalGameState.load(args[1], utt);
            p0 = args[2];
            p1 = args[3];
        } else {
            initial = scenario(utt);
        }
        firstFreeId = Unit.next_ID;
        int[] first = play(initial, utt, p0, p1);
        for (int i = 0; i < WARMUP_GAMES; i++) play(initial, utt, p0, p1);  // JIT warm-up
        long games = 0, cycles = 0;
        long start = System.nanoTime(), budget = (long) (seconds * 1e9);
        while (System.nanoTime() - start < budget) {
            cycles += play(initial, utt, p0, p1)[0];
            games++;
        }
        double elapsed = (System.nanoTime() - start) / 1e9;
        System.out.printf(java.util.Locale.ROOT,
                "{\"games_per_s\": %.3f, \"cycles_per_s\": %.3f, \"cycles\": %d, \"winner\": %d}%n",
                games / elapsed, cycles / elapsed, first[0], first[1]);
    }
}
