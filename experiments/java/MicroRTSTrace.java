// Plays a game in the real Java MicroRTS engine and writes it in this project's trace format
// (microrts_env/trace, docs/trace-format.md): the Java side of the cross-check in tests/test_java_crosscheck.py.
//
// Build and run (the jar is not in this repository; pass its path):
//   javac -cp microrts.jar -d OUT MicroRTSTrace.java
//   java -cp microrts.jar:OUT MicroRTSTrace MAP.xml [--utt V] [--conflict C] [--p0 P] [--p1 P] [--pf astar|bfs]
//        [--max-cycles N] [--seed S] [--map-name NAME] [--out FILE]
//   java -cp microrts.jar:OUT MicroRTSTrace --batch JOBS      (one game per line: the arguments above, tab-separated)
//
// Policies: rush (every idle own unit with canAttack && !canHarvest attacks the closest enemy, Manhattan distance,
// first in unit-list order on ties: the combat part of LightRush), hold (MicroRTS's Idle abstract action for every
// own unit whose type canAttack) and idle (ai.PassiveAI). The game loop: docs/rules.md. A seed S >= 0 sets
// UnitAction.r = new Random(S) (v3 damage), GameState.r = new Random(S + 1) (CANCEL_RANDOM) and
// Sampler.generator = new Random(S + 2) before the game; -1 leaves them unseeded.

import ai.PassiveAI;
import ai.abstraction.AbstractAction;
import ai.abstraction.AbstractionLayerAI;
import ai.abstraction.Attack;
import ai.abstraction.pathfinding.AStarPathFinding;
import ai.abstraction.pathfinding.BFSPathFinding;
import ai.abstraction.pathfinding.PathFinding;
import ai.core.AI;
import ai.core.ParameterSpecification;
import java.io.BufferedReader;
import java.io.FileReader;
import java.io.PrintStream;
import java.lang.reflect.Field;
import java.util.ArrayList;
import java.util.HashMap;
import java.util.LinkedHashMap;
import java.util.List;
import java.util.Map;
import java.util.Random;
import rts.GameState;
import rts.PhysicalGameState;
import rts.PlayerAction;
import rts.UnitAction;
import rts.UnitActionAssignment;
import rts.units.Unit;
import rts.units.UnitTypeTable;
import util.Pair;

public class MicroRTSTrace {
    static final String[] ACTION_NAMES = {"wait", "move", "harvest", "return", "produce", "attack_location"};
    static final String[] DIRECTION_NAMES = {"up", "right", "down", "left"};

    /** Attacks completed by the current cycle, in engine execution order (filled by TracedAttack.execute). */
    static final List<String> attackEvents = new ArrayList<>();
    /** Per-player tallies of the attacks, indexed [player]. */
    static int[] damage, damageRaw, attacks, hits, deadAttacks, kills, friendly;

    /** A copy of an ATTACK_LOCATION action (same type, cell, ETA, equality, no reservations) whose execute records
     *  the attack before and after calling the real UnitAction.execute. */
    static class TracedAttack extends UnitAction {
        TracedAttack(UnitAction a) {
            super(UnitAction.TYPE_ATTACK_LOCATION, a.getLocationX(), a.getLocationY());
        }

        @Override
        public void execute(Unit u, GameState s) {
            PhysicalGameState pgs = s.getPhysicalGameState();
            int p = u.getPlayer();
            boolean alive = pgs.getUnits().contains(u);
            Unit v = pgs.getUnitAt(getLocationX(), getLocationY());
            int before = v == null ? 0 : v.getHitPoints();
            super.execute(u, s);
            StringBuilder b = new StringBuilder();
            b.append("{\"ev\":\"attack\",\"by\":").append(u.getID()).append(",\"p\":").append(p)
             .append(",\"at\":[").append(getLocationX()).append(',').append(getLocationY())
             .append("],\"attacker_alive\":").append(alive);
            attacks[p]++;
            if (!alive) deadAttacks[p]++;
            if (v == null) {
                b.append(",\"victim\":null}");
            } else {
                int after = v.getHitPoints(), dmg = before - after;
                b.append(",\"victim\":").append(v.getID()).append(",\"vp\":").append(v.getPlayer())
                 .append(",\"vtype\":\"").append(v.getType().name).append("\",\"hp_before\":").append(before)
                 .append(",\"hp_after\":").append(after).append(",\"dmg\":").append(dmg)
                 .append(",\"killed\":").append(after <= 0).append('}');
                hits[p]++;
                if (v.getPlayer() == p) {
                    friendly[p]++;
                } else {
                    damageRaw[p] += dmg;
                    damage[p] += Math.min(dmg, before);
                    if (after <= 0) kills[p]++;
                }
            }
            attackEvents.add(b.toString());
        }
    }

    /** The combat part of LightRush (docs/rules.md, "The policies"). */
    static class ClosestRush extends AbstractionLayerAI {
        ClosestRush(PathFinding pf) { super(pf); }

        @Override
        public PlayerAction getAction(int player, GameState gs) {
            PhysicalGameState pgs = gs.getPhysicalGameState();
            for (Unit u : pgs.getUnits()) {
                if (u.getPlayer() != player || !u.getType().canAttack || u.getType().canHarvest
                        || gs.getActionAssignment(u) != null) continue;
                Unit closest = null;
                int best = 0;
                for (Unit v : pgs.getUnits()) {
                    if (v.getPlayer() < 0 || v.getPlayer() == player) continue;
                    int d = Math.abs(v.getX() - u.getX()) + Math.abs(v.getY() - u.getY());
                    if (closest == null || d < best) {
                        closest = v;
                        best = d;
                    }
                }
                if (closest != null) attack(u, closest);
            }
            return translateActions(player, gs);
        }

        @Override
        public AI clone() { return new ClosestRush(pf); }

        @Override
        public List<ParameterSpecification> getParameters() { return new ArrayList<>(); }
    }

    /** MicroRTS's Idle abstract action for every own unit that can attack (Workers included). */
    static class Hold extends AbstractionLayerAI {
        Hold(PathFinding pf) { super(pf); }

        @Override
        public PlayerAction getAction(int player, GameState gs) {
            for (Unit u : gs.getPhysicalGameState().getUnits()) {
                if (u.getPlayer() == player && u.getType().canAttack && gs.getActionAssignment(u) == null) idle(u);
            }
            return translateActions(player, gs);
        }

        @Override
        public AI clone() { return new Hold(pf); }

        @Override
        public List<ParameterSpecification> getParameters() { return new ArrayList<>(); }
    }

    static AI policy(String name, String pf, UnitTypeTable utt) {
        PathFinding finder;
        if (pf.equals("astar")) finder = new AStarPathFinding();
        else if (pf.equals("bfs")) finder = new BFSPathFinding();
        else throw new IllegalArgumentException("unknown pathfinder " + pf);
        switch (name) {
            case "rush": return new ClosestRush(finder);
            case "hold": return new Hold(finder);
            case "idle": return new PassiveAI(utt);
            default: throw new IllegalArgumentException("unknown policy " + name);
        }
    }

    static void setStatic(Class<?> c, String field, Object value) throws Exception {
        Field f = c.getDeclaredField(field);
        f.setAccessible(true);
        f.set(null, value);
    }

    static Object getField(Object o, Class<?> c, String field) throws Exception {
        Field f = c.getDeclaredField(field);
        f.setAccessible(true);
        return f.get(o);
    }

    static String actionFields(int type, int param, int x, int y) {
        StringBuilder b = new StringBuilder("\"act\":\"").append(ACTION_NAMES[type]).append('"');
        if (type == UnitAction.TYPE_NONE) b.append(",\"dur\":").append(param);
        else if (type == UnitAction.TYPE_MOVE) b.append(",\"dir\":\"").append(DIRECTION_NAMES[param]).append('"');
        else if (type == UnitAction.TYPE_ATTACK_LOCATION) b.append(",\"tx\":").append(x).append(",\"ty\":").append(y);
        return b.toString();
    }

    static String unitHead(Unit u) {
        return "{\"id\":" + u.getID() + ",\"p\":" + u.getPlayer() + ",\"type\":\"" + u.getType().name + "\",\"x\":"
                + u.getX() + ",\"y\":" + u.getY() + ",\"hp\":" + u.getHitPoints();
    }

    /** A proposed order and why the engine replaced it ("illegal" / "conflict"), or null. */
    static class Proposal {
        final Unit unit;
        final int type, param, x, y;
        final boolean illegal;
        String replaced;

        Proposal(Unit u, UnitAction a, boolean illegal) {
            unit = u;
            type = a.getType();
            param = a.getDirection();
            x = a.getLocationX();
            y = a.getLocationY();
            this.illegal = illegal;
        }

        boolean sameAs(UnitAction a) {
            if (a.getType() != type) return false;
            if (type == UnitAction.TYPE_ATTACK_LOCATION) return a.getLocationX() == x && a.getLocationY() == y;
            return a.getDirection() == param;
        }
    }

    /** Wraps the PlayerAction's attacks and records its proposals with issueSafe's legality test. */
    static List<Proposal> prepare(PlayerAction pa, GameState gs) {
        PhysicalGameState pgs = gs.getPhysicalGameState();
        List<Proposal> out = new ArrayList<>();
        for (Pair<Unit, UnitAction> p : pa.getActions()) {
            if (p.m_b.getType() == UnitAction.TYPE_ATTACK_LOCATION) p.m_b = new TracedAttack(p.m_b);
            boolean illegal = !p.m_a.canExecuteAction(p.m_b, gs);
            for (int pos : p.m_b.resourceUsage(p.m_a, pgs).getPositionsUsed()) {
                int x = pos % pgs.getWidth(), y = pos / pgs.getWidth();
                if (pgs.getTerrain(x, y) != PhysicalGameState.TERRAIN_NONE || pgs.getUnitAt(x, y) != null) {
                    illegal = true;
                }
            }
            out.add(new Proposal(p.m_a, p.m_b, illegal));
        }
        return out;
    }

    static String unitLine(Unit u, GameState gs, AI[] ais, Proposal intent) throws Exception {
        StringBuilder b = new StringBuilder(unitHead(u));
        UnitActionAssignment uaa = gs.getActionAssignment(u);
        if (uaa == null) {
            b.append(",\"act\":null");
        } else {
            UnitAction a = uaa.action;
            b.append(',').append(actionFields(a.getType(), a.getDirection(), a.getLocationX(), a.getLocationY()));
            b.append(",\"start\":").append(uaa.time).append(",\"end\":").append(uaa.time + a.ETA(u));
        }
        if (intent != null) {
            b.append(",\"intent\":{").append(actionFields(intent.type, intent.param, intent.x, intent.y))
             .append("},\"replaced\":\"").append(intent.replaced).append('"');
        }
        if (u.getPlayer() < 0) {
            b.append(",\"aa\":null");
        } else if (ais[u.getPlayer()] instanceof AbstractionLayerAI) {
            AbstractAction aa = ((AbstractionLayerAI) ais[u.getPlayer()]).getAbstractAction(u);
            if (aa == null) {
                b.append(",\"aa\":null");
            } else {
                b.append(",\"aa\":\"").append(aa.getClass().getSimpleName()).append('"');
                if (aa instanceof Attack) {
                    b.append(",\"tgt\":").append(((Unit) getField(aa, Attack.class, "target")).getID());
                }
            }
        }
        return b.append('}').toString();
    }

    static String cycleLine(GameState gs, AI[] ais, Map<Unit, Proposal> intents, List<String> events, boolean fin)
            throws Exception {
        StringBuilder b = new StringBuilder("{\"t\":").append(gs.getTime());
        if (fin) b.append(",\"final\":true");
        b.append(",\"units\":[");
        boolean first = true;
        for (Unit u : gs.getPhysicalGameState().getUnits()) {
            if (!first) b.append(',');
            first = false;
            b.append(unitLine(u, gs, ais, intents.get(u)));
        }
        b.append("],\"events\":[").append(String.join(",", events)).append("]}");
        return b.toString();
    }

    static String pair(int[] a) { return "[" + a[0] + "," + a[1] + "]"; }

    static void play(Map<String, String> opt, PrintStream out) throws Exception {
        int version = Integer.parseInt(opt.getOrDefault("utt", "1"));
        int conflict = Integer.parseInt(opt.getOrDefault("conflict", "1"));
        String p0 = opt.getOrDefault("p0", "rush"), p1 = opt.getOrDefault("p1", "rush");
        String pf = opt.getOrDefault("pf", "astar");
        int maxCycles = Integer.parseInt(opt.getOrDefault("max-cycles", "3000"));
        long seed = Long.parseLong(opt.getOrDefault("seed", "-1"));
        UnitTypeTable utt = new UnitTypeTable(version, conflict);
        PhysicalGameState pgs = PhysicalGameState.load(opt.get("map"), utt);
        if (seed >= 0) {
            UnitAction.r = new Random(seed);
            setStatic(GameState.class, "r", new Random(seed + 1));
            setStatic(util.Sampler.class, "generator", new Random(seed + 2));
        }
        damage = new int[2]; damageRaw = new int[2]; attacks = new int[2]; hits = new int[2];
        deadAttacks = new int[2]; kills = new int[2]; friendly = new int[2];
        int[] cancelled = new int[2], illegal = new int[2];
        Map<Unit, Integer> hp0 = new LinkedHashMap<>();
        StringBuilder h = new StringBuilder("{\"scenario\":{\"w\":").append(pgs.getWidth()).append(",\"h\":")
                .append(pgs.getHeight()).append(",\"utt\":").append(version).append(",\"conflict\":").append(conflict)
                .append(",\"p0\":\"").append(p0).append("\",\"p1\":\"").append(p1).append("\",\"pf\":\"").append(pf)
                .append("\",\"max_cycles\":").append(maxCycles).append(",\"seed\":").append(seed);
        if (opt.containsKey("map-name")) h.append(",\"map\":\"").append(opt.get("map-name")).append('"');
        h.append(",\"units\":[");
        List<String> parts = new ArrayList<>();
        for (Unit u : pgs.getUnits()) {
            parts.add(unitHead(u) + "}");
            hp0.put(u, u.getHitPoints());
        }
        h.append(String.join(",", parts)).append(']');
        parts.clear();
        for (int y = 0; y < pgs.getHeight(); y++) {
            for (int x = 0; x < pgs.getWidth(); x++) {
                if (pgs.getTerrain(x, y) != PhysicalGameState.TERRAIN_NONE) parts.add("[" + x + "," + y + "]");
            }
        }
        if (!parts.isEmpty()) h.append(",\"walls\":[").append(String.join(",", parts)).append(']');
        out.println(h.append("}}"));

        GameState gs = new GameState(pgs, utt);
        AI[] ais = {policy(p0, pf, utt), policy(p1, pf, utt)};
        List<String> events = new ArrayList<>();
        boolean gameover = false;
        while (!gameover && gs.getTime() < maxCycles) {
            PlayerAction pa0 = ais[0].getAction(0, gs);
            PlayerAction pa1 = ais[1].getAction(1, gs);
            List<Proposal> proposals = prepare(pa0, gs);
            gs.issueSafe(pa0);
            proposals.addAll(prepare(pa1, gs));
            gs.issueSafe(pa1);
            Map<Unit, Proposal> intents = new HashMap<>();
            for (Proposal p : proposals) {
                UnitAction now = gs.getActionAssignment(p.unit).action;
                if (p.sameAs(now)) continue;
                boolean older = now.getType() == UnitAction.TYPE_NONE && now.getDirection() == -1;
                p.replaced = p.illegal || older ? "illegal" : "conflict";
                (p.illegal || older ? illegal : cancelled)[p.unit.getPlayer()]++;
                intents.put(p.unit, p);
            }
            out.println(cycleLine(gs, ais, intents, events, false));
            Map<Unit, int[]> before = new HashMap<>();
            for (Unit u : gs.getPhysicalGameState().getUnits()) before.put(u, new int[]{u.getX(), u.getY()});
            attackEvents.clear();
            gameover = gs.cycle();
            events = new ArrayList<>(attackEvents);
            for (Unit u : gs.getPhysicalGameState().getUnits()) {
                int[] from = before.get(u);
                if (from != null && (from[0] != u.getX() || from[1] != u.getY())) {
                    events.add("{\"ev\":\"move\",\"id\":" + u.getID() + ",\"from\":[" + from[0] + "," + from[1]
                            + "],\"to\":[" + u.getX() + "," + u.getY() + "]}");
                }
            }
        }
        out.println(cycleLine(gs, ais, new HashMap<>(), events, true));
        int[] hp = new int[2], alive = new int[2], taken = new int[2];
        List<Unit> now = gs.getPhysicalGameState().getUnits();
        for (Map.Entry<Unit, Integer> e : hp0.entrySet()) {
            Unit u = e.getKey();
            if (u.getPlayer() < 0) continue;
            boolean on = now.contains(u);
            taken[u.getPlayer()] += e.getValue() - (on ? u.getHitPoints() : 0);
            if (on) {
                hp[u.getPlayer()] += u.getHitPoints();
                alive[u.getPlayer()]++;
            }
        }
        out.println("{\"summary\":true,\"cycles\":" + gs.getTime() + ",\"gameover\":" + gameover + ",\"winner\":"
                + gs.winner() + ",\"hp\":" + pair(hp) + ",\"units_alive\":" + pair(alive) + ",\"damage_dealt\":"
                + pair(damage) + ",\"damage_dealt_raw\":" + pair(damageRaw) + ",\"damage_taken\":" + pair(taken)
                + ",\"attacks_completed\":" + pair(attacks) + ",\"attacks_hit\":" + pair(hits)
                + ",\"attacks_completed_by_dead_attacker\":" + pair(deadAttacks) + ",\"kills\":" + pair(kills)
                + ",\"friendly_fire_hits\":" + pair(friendly) + ",\"intended_moves_cancelled\":" + pair(cancelled)
                + ",\"intents_replaced_other\":" + pair(illegal) + "}");
    }

    /** MAP [--key value ...] into a map with the key "map" for MAP. */
    static Map<String, String> options(String[] args) {
        Map<String, String> opt = new HashMap<>();
        for (int i = 0; i < args.length; i++) {
            if (args[i].startsWith("--")) {
                if (i + 1 >= args.length) throw new IllegalArgumentException(args[i] + " needs a value");
                opt.put(args[i].substring(2), args[++i]);
            } else {
                opt.put("map", args[i]);
            }
        }
        if (!opt.containsKey("map")) throw new IllegalArgumentException("no map file given");
        return opt;
    }

    static void run(String[] args) throws Exception {
        Map<String, String> opt = options(args);
        if (opt.containsKey("out")) {
            try (PrintStream out = new PrintStream(opt.get("out"), "UTF-8")) {
                play(opt, out);
            }
        } else {
            play(opt, System.out);
        }
    }

    public static void main(String[] args) throws Exception {
        if (args.length == 2 && args[0].equals("--batch")) {
            try (BufferedReader r = new BufferedReader(new FileReader(args[1]))) {
                for (String line; (line = r.readLine()) != null; ) {
                    if (!line.isBlank()) run(line.split("\t"));
                }
            }
        } else {
            run(args);
        }
    }
}
