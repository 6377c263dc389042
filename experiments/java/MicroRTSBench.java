// Speed of the Java MicroRTS engine on our default scenario, LightRush vs LightRush (experiments/commands/bench.py).
//
// Build and run (the jar is not in this repository; pass its path):
//   javac -cp microrts.jar -d OUT MicroRTSBench.java && java -cp microrts.jar:OUT MicroRTSBench SECONDS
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

    /** One game from a clone of ``initial`` with fresh AIs (as stock LightRush(utt): LightRush(utt, new
     *  AStarPathFinding())), the loop of tests/GameVisualSimulationTest.java; returns {cycles, winner}. */
    static int[] play(PhysicalGameState initial, UnitTypeTable utt) throws Exception {  // AI.getAction throws Exception
        GameState gs = new GameState(initial.clone(), utt);
        AI ai0 = new LightRush(utt, new AStarPathFinding());
        AI ai1 = new LightRush(utt, new AStarPathFinding());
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

    public static void main(String[] args) throws Exception {
        double seconds = args.length > 0 ? Double.parseDouble(args[0]) : 5.0;
        UnitTypeTable utt = new UnitTypeTable(UnitTypeTable.VERSION_ORIGINAL,
                UnitTypeTable.MOVE_CONFLICT_RESOLUTION_CANCEL_BOTH);
        PhysicalGameState initial = scenario(utt);
        int[] first = play(initial, utt);
        for (int i = 0; i < WARMUP_GAMES; i++) play(initial, utt);  // JIT warm-up
        long games = 0, cycles = 0;
        long start = System.nanoTime(), budget = (long) (seconds * 1e9);
        while (System.nanoTime() - start < budget) {
            cycles += play(initial, utt)[0];
            games++;
        }
        double elapsed = (System.nanoTime() - start) / 1e9;
        System.out.printf(java.util.Locale.ROOT,
                "{\"games_per_s\": %.3f, \"cycles_per_s\": %.3f, \"cycles\": %d, \"winner\": %d}%n",
                games / elapsed, cycles / elapsed, first[0], first[1]);
    }
}
