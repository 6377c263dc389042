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
// own unit whose type canAttack) and idle (ai.PassiveAI): the tactical policies. Besides them, the full-game AIs
// MicroRTS ships, by their simple class name (MICRORTS_AIS), built as new X(utt), or new X(utt, new BFSPathFinding())
// with --pf bfs for the AbstractionLayerAI ones. A game with a full-game AI for either player is a full game: its
// trace carries the "economy" additions of docs/trace-format.md ("Full games"); a game of two tactical policies
// writes exactly the tactical format. The game loop: docs/rules.md. Unit.next_ID is set to 0 before each map is
// loaded, so map units keep their XML ids and produced units take max(id) + 1, + 2, ... in creation order.
//
// Seeds: a seed S >= 0 sets, before the game and in this order, UnitAction.r = new Random(S) (v3 damage),
// GameState.r = new Random(S + 1) (CANCEL_RANDOM) and Sampler.generator = new Random(S + 2) (the one JVM-wide stream
// of RandomBiasedAI's and RandomBiasedSingleUnitAI's action draws, shared by both players), then, once both AIs are
// built, player p's AI's own field "Random r" (declared by its class: RandomBiasedAI, RandomBiasedSingleUnitAI and
// the AbstractionLayerAI family have one) = new Random(S + 3 + p). Of these fields only RandomBiasedSingleUnitAI's
// is ever drawn from (its choice of the unit to order). -1 leaves every generator unseeded.

import ai.PassiveAI;
import ai.abstraction.AbstractAction;
import ai.abstraction.AbstractionLayerAI;
import ai.abstraction.Attack;
import ai.abstraction.Build;
import ai.abstraction.Harvest;
import ai.abstraction.Train;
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
import rts.units.UnitType;
import rts.units.UnitTypeTable;
import util.Pair;

public class MicroRTSTrace {
    static final String[] ACTION_NAMES = {"wait", "move", "harvest", "return", "produce", "attack_location"};
    static final String[] DIRECTION_NAMES = {"up", "right", "down", "left"};
    /** The full-game AIs by simple class name, with their package. */
    static final Map<String, String> MICRORTS_AIS = new LinkedHashMap<>();
    static {
        for (String name : new String[]{"PassiveAI", "RandomAI", "RandomBiasedAI", "RandomBiasedSingleUnitAI"}) {
            MICRORTS_AIS.put(name, "ai." + name);
        }
        for (String kind : new String[]{"Worker", "Light", "Heavy", "Ranged"}) {
            for (String plan : new String[]{"Rush", "Defense"}) {
                MICRORTS_AIS.put(kind + plan, "ai.abstraction." + kind + plan);
            }
        }
    }

    /** Attacks completed by the current cycle, in engine execution order (filled by TracedAttack.execute). */
    static final List<String> attackEvents = new ArrayList<>();
    /** Units produced by the current cycle, in creation order (filled by TracedProduce.execute). */
    static final List<String> produceEvents = new ArrayList<>();
    /** Every unit of the game with its hit points when it appeared (at load or when produced). */
    static final Map<Unit, Integer> firstHp = new LinkedHashMap<>();
    /** Per-player tallies of the attacks and productions, indexed [player]. */
    static int[] damage, damageRaw, attacks, hits, deadAttacks, kills, friendly, produced;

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

    /** A copy of a PRODUCE action (same type, direction, unit type, ETA, equality and reservations) whose execute
     *  records the unit the real UnitAction.execute appended to the unit list. */
    static class TracedProduce extends UnitAction {
        TracedProduce(UnitAction a) {
            super(UnitAction.TYPE_PRODUCE, a.getDirection(), a.getUnitType());
        }

        @Override
        public void execute(Unit u, GameState s) {
            List<Unit> units = s.getPhysicalGameState().getUnits();
            super.execute(u, s);
            Unit made = units.get(units.size() - 1);
            firstHp.put(made, made.getHitPoints());
            produced[u.getPlayer()]++;
            produceEvents.add("{\"ev\":\"produce\",\"by\":" + u.getID() + ",\"unit\":" + made.getID() + ",\"type\":\""
                    + made.getType().name + "\",\"at\":[" + made.getX() + "," + made.getY() + "]}");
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

    /** A tactical policy (rush, hold, idle) or a full-game AI of MICRORTS_AIS. */
    static AI policy(String name, String pf, UnitTypeTable utt) throws Exception {
        PathFinding finder;
        if (pf.equals("astar")) finder = new AStarPathFinding();
        else if (pf.equals("bfs")) finder = new BFSPathFinding();
        else throw new IllegalArgumentException("unknown pathfinder " + pf);
        switch (name) {
            case "rush": return new ClosestRush(finder);
            case "hold": return new Hold(finder);
            case "idle": return new PassiveAI(utt);
            default: break;
        }
        if (!MICRORTS_AIS.containsKey(name)) throw new IllegalArgumentException("unknown policy " + name);
        Class<?> c = Class.forName(MICRORTS_AIS.get(name));
        if (pf.equals("bfs") && AbstractionLayerAI.class.isAssignableFrom(c)) {
            return (AI) c.getConstructor(UnitTypeTable.class, PathFinding.class).newInstance(utt, finder);
        }
        return (AI) c.getConstructor(UnitTypeTable.class).newInstance(utt);
    }

    /** Seeds the AI's own field "Random r", if its class declares one. */
    static void seedOwnRandom(AI ai, long seed) throws Exception {
        for (Field f : ai.getClass().getDeclaredFields()) {
            if (f.getName().equals("r") && f.getType() == Random.class) {
                f.setAccessible(true);
                f.set(ai, new Random(seed));
            }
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

    static String actionFields(int type, int param, int x, int y, UnitType ptype) {
        StringBuilder b = new StringBuilder("\"act\":\"").append(ACTION_NAMES[type]).append('"');
        if (type == UnitAction.TYPE_NONE) b.append(",\"dur\":").append(param);
        else if (type == UnitAction.TYPE_ATTACK_LOCATION) b.append(",\"tx\":").append(x).append(",\"ty\":").append(y);
        else b.append(",\"dir\":\"").append(DIRECTION_NAMES[param]).append('"');
        if (type == UnitAction.TYPE_PRODUCE) b.append(",\"ptype\":\"").append(ptype.name).append('"');
        return b.toString();
    }

    static String unitHead(Unit u, boolean economy) {
        return "{\"id\":" + u.getID() + ",\"p\":" + u.getPlayer() + ",\"type\":\"" + u.getType().name + "\",\"x\":"
                + u.getX() + ",\"y\":" + u.getY() + ",\"hp\":" + u.getHitPoints()
                + (economy ? ",\"r\":" + u.getResources() : "");
    }

    /** A proposed order and why the engine replaced it ("illegal" / "conflict"), or null. */
    static class Proposal {
        final Unit unit;
        final int type, param, x, y;
        final UnitType ptype;
        final boolean illegal;
        String replaced;

        Proposal(Unit u, UnitAction a, boolean illegal) {
            unit = u;
            type = a.getType();
            param = a.getDirection();
            x = a.getLocationX();
            y = a.getLocationY();
            ptype = a.getUnitType();
            this.illegal = illegal;
        }

        boolean sameAs(UnitAction a) {
            if (a.getType() != type) return false;
            if (type == UnitAction.TYPE_ATTACK_LOCATION) return a.getLocationX() == x && a.getLocationY() == y;
            return a.getDirection() == param;
        }
    }

    /** Wraps the PlayerAction's attacks and productions and records its proposals with issueSafe's legality test. */
    static List<Proposal> prepare(PlayerAction pa, GameState gs) {
        PhysicalGameState pgs = gs.getPhysicalGameState();
        List<Proposal> out = new ArrayList<>();
        for (Pair<Unit, UnitAction> p : pa.getActions()) {
            if (p.m_b.getType() == UnitAction.TYPE_ATTACK_LOCATION) p.m_b = new TracedAttack(p.m_b);
            if (p.m_b.getType() == UnitAction.TYPE_PRODUCE) p.m_b = new TracedProduce(p.m_b);
            boolean illegal = !p.m_a.canExecuteAction(p.m_b, gs);
            // issueSafe tests the cells of an order it kept only (a Build's produce can name a cell off the map)
            for (int pos : illegal ? List.<Integer>of() : p.m_b.resourceUsage(p.m_a, pgs).getPositionsUsed()) {
                int x = pos % pgs.getWidth(), y = pos / pgs.getWidth();
                if (pgs.getTerrain(x, y) != PhysicalGameState.TERRAIN_NONE || pgs.getUnitAt(x, y) != null) {
                    illegal = true;
                }
            }
            out.add(new Proposal(p.m_a, p.m_b, illegal));
        }
        return out;
    }

    static String id(Object unit) { return unit == null ? "null" : String.valueOf(((Unit) unit).getID()); }

    /** The "aa" field of a unit of an AbstractionLayerAI and the fields of its abstract action. */
    static String abstractActionFields(AbstractAction aa) throws Exception {
        if (aa == null) return ",\"aa\":null";
        StringBuilder b = new StringBuilder(",\"aa\":\"").append(aa.getClass().getSimpleName()).append('"');
        if (aa instanceof Attack) {
            b.append(",\"tgt\":").append(id(getField(aa, Attack.class, "target")));
        } else if (aa instanceof Harvest) {
            b.append(",\"tgt\":").append(id(getField(aa, Harvest.class, "target")))
             .append(",\"base\":").append(id(getField(aa, Harvest.class, "base")));
        } else if (aa instanceof Train) {
            b.append(",\"train\":\"").append(((UnitType) getField(aa, Train.class, "type")).name).append('"');
        } else if (aa instanceof Build) {
            b.append(",\"build\":\"").append(((UnitType) getField(aa, Build.class, "type")).name)
             .append("\",\"bx\":").append(getField(aa, Build.class, "x"))
             .append(",\"by\":").append(getField(aa, Build.class, "y"));
        }
        return b.toString();
    }

    static String unitLine(Unit u, GameState gs, AI[] ais, Proposal intent, boolean economy) throws Exception {
        StringBuilder b = new StringBuilder(unitHead(u, economy));
        UnitActionAssignment uaa = gs.getActionAssignment(u);
        if (uaa == null) {
            b.append(",\"act\":null");
        } else {
            UnitAction a = uaa.action;
            b.append(',').append(actionFields(a.getType(), a.getDirection(), a.getLocationX(), a.getLocationY(),
                    a.getUnitType()));
            b.append(",\"start\":").append(uaa.time).append(",\"end\":").append(uaa.time + a.ETA(u));
        }
        if (intent != null) {
            b.append(",\"intent\":{")
             .append(actionFields(intent.type, intent.param, intent.x, intent.y, intent.ptype))
             .append("},\"replaced\":\"").append(intent.replaced).append('"');
        }
        if (u.getPlayer() < 0) {
            b.append(",\"aa\":null");
        } else if (ais[u.getPlayer()] instanceof AbstractionLayerAI) {
            b.append(abstractActionFields(((AbstractionLayerAI) ais[u.getPlayer()]).getAbstractAction(u)));
        }
        return b.append('}').toString();
    }

    static String cycleLine(GameState gs, AI[] ais, Map<Unit, Proposal> intents, List<String> events, boolean fin,
            boolean economy) throws Exception {
        StringBuilder b = new StringBuilder("{\"t\":").append(gs.getTime());
        if (fin) b.append(",\"final\":true");
        if (economy) b.append(",\"res\":").append(pair(resources(gs.getPhysicalGameState())));
        b.append(",\"units\":[");
        boolean first = true;
        for (Unit u : gs.getPhysicalGameState().getUnits()) {
            if (!first) b.append(',');
            first = false;
            b.append(unitLine(u, gs, ais, intents.get(u), economy));
        }
        b.append("],\"events\":[").append(String.join(",", events)).append("]}");
        return b.toString();
    }

    static String pair(int[] a) { return "[" + a[0] + "," + a[1] + "]"; }

    static int[] resources(PhysicalGameState pgs) {
        return new int[]{pgs.getPlayer(0).getResources(), pgs.getPlayer(1).getResources()};
    }

    /** Seeds MicroRTS's generators and the AIs' own as the header comment says (seed < 0: none). */
    static void seed(long seed, AI[] ais) throws Exception {
        if (seed < 0) return;
        UnitAction.r = new Random(seed);
        setStatic(GameState.class, "r", new Random(seed + 1));
        setStatic(util.Sampler.class, "generator", new Random(seed + 2));
        for (int p = 0; p < 2; p++) seedOwnRandom(ais[p], seed + 3 + p);
    }

    /** A game's settings, from the command line's options (see the header comment). */
    static class Settings {
        final int version, conflict, maxCycles;
        final String p0, p1, pf, mapName;
        final long seed;
        /** A full game: either player is a full-game AI (MICRORTS_AIS). */
        final boolean economy;

        Settings(Map<String, String> opt) {
            version = Integer.parseInt(opt.getOrDefault("utt", "1"));
            conflict = Integer.parseInt(opt.getOrDefault("conflict", "1"));
            p0 = opt.getOrDefault("p0", "rush");
            p1 = opt.getOrDefault("p1", "rush");
            pf = opt.getOrDefault("pf", "astar");
            maxCycles = Integer.parseInt(opt.getOrDefault("max-cycles", "3000"));
            seed = Long.parseLong(opt.getOrDefault("seed", "-1"));
            mapName = opt.get("map-name");
            economy = MICRORTS_AIS.containsKey(p0) || MICRORTS_AIS.containsKey(p1);
        }
    }

    static String header(Settings g, PhysicalGameState pgs) {
        StringBuilder h = new StringBuilder("{\"scenario\":{\"w\":").append(pgs.getWidth()).append(",\"h\":")
                .append(pgs.getHeight()).append(",\"utt\":").append(g.version).append(",\"conflict\":")
                .append(g.conflict).append(",\"p0\":\"").append(g.p0).append("\",\"p1\":\"").append(g.p1)
                .append("\",\"pf\":\"").append(g.pf).append("\",\"max_cycles\":").append(g.maxCycles)
                .append(",\"seed\":").append(g.seed);
        if (g.mapName != null) h.append(",\"map\":\"").append(g.mapName).append('"');
        if (g.economy) h.append(",\"economy\":true,\"res\":").append(pair(resources(pgs)));
        h.append(",\"units\":[");
        List<String> parts = new ArrayList<>();
        for (Unit u : pgs.getUnits()) parts.add(unitHead(u, g.economy) + "}");
        h.append(String.join(",", parts)).append(']');
        parts.clear();
        for (int y = 0; y < pgs.getHeight(); y++) {
            for (int x = 0; x < pgs.getWidth(); x++) {
                if (pgs.getTerrain(x, y) != PhysicalGameState.TERRAIN_NONE) parts.add("[" + x + "," + y + "]");
            }
        }
        if (!parts.isEmpty()) h.append(",\"walls\":[").append(String.join(",", parts)).append(']');
        return h.append("}}").toString();
    }

    static void play(Map<String, String> opt, PrintStream out) throws Exception {
        Settings g = new Settings(opt);
        boolean economy = g.economy;
        UnitTypeTable utt = new UnitTypeTable(g.version, g.conflict);
        Unit.next_ID = 0;
        PhysicalGameState pgs = PhysicalGameState.load(opt.get("map"), utt);
        damage = new int[2]; damageRaw = new int[2]; attacks = new int[2]; hits = new int[2];
        deadAttacks = new int[2]; kills = new int[2]; friendly = new int[2]; produced = new int[2];
        int[] cancelled = new int[2], illegal = new int[2];
        firstHp.clear();
        for (Unit u : pgs.getUnits()) firstHp.put(u, u.getHitPoints());
        out.println(header(g, pgs));

        GameState gs = new GameState(pgs, utt);
        AI[] ais = {policy(g.p0, g.pf, utt), policy(g.p1, g.pf, utt)};
        seed(g.seed, ais);
        List<String> events = new ArrayList<>();
        boolean gameover = false;
        while (!gameover && gs.getTime() < g.maxCycles) {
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
            out.println(cycleLine(gs, ais, intents, events, false, economy));
            Map<Unit, int[]> before = new HashMap<>();
            for (Unit u : gs.getPhysicalGameState().getUnits()) before.put(u, new int[]{u.getX(), u.getY()});
            attackEvents.clear();
            produceEvents.clear();
            gameover = gs.cycle();
            events = new ArrayList<>(attackEvents);
            events.addAll(produceEvents);
            for (Unit u : gs.getPhysicalGameState().getUnits()) {
                int[] from = before.get(u);
                if (from != null && (from[0] != u.getX() || from[1] != u.getY())) {
                    events.add("{\"ev\":\"move\",\"id\":" + u.getID() + ",\"from\":[" + from[0] + "," + from[1]
                            + "],\"to\":[" + u.getX() + "," + u.getY() + "]}");
                }
            }
        }
        out.println(cycleLine(gs, ais, new HashMap<>(), events, true, economy));
        out.println(summary(gs, gameover, cancelled, illegal, economy));
    }

    static String summary(GameState gs, boolean gameover, int[] cancelled, int[] illegal, boolean economy) {
        int[] hp = new int[2], alive = new int[2], taken = new int[2];
        List<Unit> now = gs.getPhysicalGameState().getUnits();
        for (Map.Entry<Unit, Integer> e : firstHp.entrySet()) {
            Unit u = e.getKey();
            if (u.getPlayer() < 0) continue;
            boolean on = now.contains(u);
            taken[u.getPlayer()] += e.getValue() - (on ? u.getHitPoints() : 0);
            if (on) {
                hp[u.getPlayer()] += u.getHitPoints();
                alive[u.getPlayer()]++;
            }
        }
        return "{\"summary\":true,\"cycles\":" + gs.getTime() + ",\"gameover\":" + gameover + ",\"winner\":"
                + gs.winner() + ",\"hp\":" + pair(hp) + ",\"units_alive\":" + pair(alive) + ",\"damage_dealt\":"
                + pair(damage) + ",\"damage_dealt_raw\":" + pair(damageRaw) + ",\"damage_taken\":" + pair(taken)
                + ",\"attacks_completed\":" + pair(attacks) + ",\"attacks_hit\":" + pair(hits)
                + ",\"attacks_completed_by_dead_attacker\":" + pair(deadAttacks) + ",\"kills\":" + pair(kills)
                + ",\"friendly_fire_hits\":" + pair(friendly) + ",\"intended_moves_cancelled\":" + pair(cancelled)
                + ",\"intents_replaced_other\":" + pair(illegal)
                + (economy ? ",\"res\":" + pair(resources(gs.getPhysicalGameState())) + ",\"produced\":"
                        + pair(produced) : "")
                + "}";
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
