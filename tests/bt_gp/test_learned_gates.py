"""The learned gates (``rl.kind = "dqn"`` / ``"actor_critic"``): the network kernels against torch autograd, one
hand-worked update per kind, the fused path against the env-API shim, Baldwinian re-initialisation (any order,
any backend), the Lamarckian arm's weights, and the settings' errors."""

from __future__ import annotations

import itertools
import json
import random

import numpy as np
import pytest
import torch

from bt_gp import Config, ConfigError, EnvConfig, GateConfig, evaluate_tree
from bt_gp.evaluation.fused import FusedEvaluator
from bt_gp.evaluation.seeds import derive_seed
from bt_gp.evaluation.shim import BTController, make_env
from bt_gp.gate import K_ACTOR_CRITIC, KINDS, N_KEYS, new_learner
from bt_gp.gate.learner import C_FILLED, C_UPDATES, gather, learn, network_values, start_episode
from bt_gp.gate.mlp import backward, forward
from bt_gp.runs.backends import ProcessBackend, SerialBackend
from bt_gp.trees.nodes import KEYS
from microrts_env import EpisodeSpec
from microrts_env.engine.prng import seed_words
from microrts_env.envs.observations import FEATURE_NAMES, N_FEATURES
from tests.bt_gp.test_fused import ENVS, random_trees
from tests.helpers import compiled_and_interpreted, result_fields

K = {name: i for i, name in enumerate(KEYS)}
LEARNED = {
    "dqn": GateConfig(kind="dqn"),
    "actor_critic": GateConfig(kind="actor_critic"),
    "dqn-replay-target-sgd": GateConfig(
        kind="dqn", replay=64, batch=4, target_period=25, optimizer="sgd", inputs="all", hidden=8, layers=2
    ),
    "dqn-local-hidden-adam": GateConfig(kind="dqn", inputs="local", layers=1, hidden=16, lr=0.01, optimizer="adam"),
    "actor_critic-local-hidden-adam": GateConfig(
        kind="actor_critic", inputs="local", layers=1, hidden=16, lr=0.01, optimizer="adam", epsilon=0.3
    ),
}
"""The defaults of each kind (linear over the context features, SGD) and networks with hidden layers, Adam, a
replay buffer and a target network."""


# ---- the network kernels against torch autograd ---------------------------------------------------------------
def torch_nets(learner, weights: np.ndarray) -> list[torch.nn.Sequential]:
    """torch float64 networks holding the learner's weights (``gate.mlp`` layout: W[i, j] row-major, then b)."""
    nets, off = [], 0
    for row in range(2 if learner.kind == K_ACTOR_CRITIC else 1):
        sizes = learner.sizes[row]
        layers = []
        for a, b in itertools.pairwise(sizes):
            lin = torch.nn.Linear(int(a), int(b)).double()
            with torch.no_grad():
                lin.weight.copy_(torch.from_numpy(weights[off : off + a * b].reshape(a, b).T.copy()))
                lin.bias.copy_(torch.from_numpy(weights[off + a * b : off + a * b + b].copy()))
            off += a * b + b
            layers += [lin, torch.nn.ReLU()]
        nets.append(torch.nn.Sequential(*layers[:-1]))
    return nets


def flat(nets: list[torch.nn.Sequential], attr: str = "data") -> np.ndarray:
    """The nets' parameters (or their ``.grad``) in ``gate.mlp`` layout."""
    out = []
    for net in nets:
        for lin in net:
            if isinstance(lin, torch.nn.Linear):
                out += [getattr(lin.weight, attr).T.reshape(-1), getattr(lin.bias, attr)]
    return torch.cat(out).detach().numpy()


def random_learner(gate: GateConfig, rng: np.random.Generator):
    learner = new_learner(gate)
    learner.weights[:] = rng.normal(0, 0.5, learner.weights.shape)
    start_episode(learner, seed_words(0), False, False)  # optimiser state empty, target = weights
    features = rng.normal(0, 1, (2, N_FEATURES)).astype(np.float32)
    gather(learner, features, 0, 0)
    gather(learner, features, 1, 1)
    return learner, features


@pytest.mark.parametrize("kind", ["dqn", "actor_critic"])
@pytest.mark.parametrize("layers,hidden,inputs", [(0, 1, "context"), (1, 16, "local"), (2, 7, "all")])
@pytest.mark.parametrize("terminal", [False, True])
def test_forward_gradient_and_adam_step_equal_torch_autograd(kind, layers, hidden, inputs, terminal):
    rng = np.random.default_rng(layers * 10 + hidden)
    gate = GateConfig(kind=kind, layers=layers, hidden=hidden, inputs=inputs, lr=0.003, optimizer="adam", gamma=0.9)
    for _ in range(5):
        learner, features = random_learner(gate, rng)
        x = torch.from_numpy(features.astype(np.float64)[:, learner.inputs])
        nets = torch_nets(learner, learner.weights.copy())
        mask = int(rng.integers(1, 2**N_KEYS))
        reward = float(rng.normal())
        keys = [k for k in range(N_KEYS) if (mask >> k) & 1]
        # forward: the gate's values
        network_values(learner)
        with torch.no_grad():
            expected = nets[0](x[0]) if kind == "dqn" else torch.softmax(nets[0](x[0]), 0)
        np.testing.assert_allclose(learner.out[0], expected.numpy(), rtol=1e-12, atol=1e-12)
        # the loss each kind descends, its gradient and one Adam step
        if kind == "dqn":
            y = reward + (0.0 if terminal else 0.9 * nets[0](x[1]).max().detach())
            loss = 0.5 * ((nets[0](x[0])[keys] - y) ** 2).sum()
        else:
            v_next = 0.0 if terminal else nets[1](x[1])[0].detach()
            td = (reward + 0.9 * v_next - nets[1](x[0])[0]).detach()
            critic = 0.5 * (reward + 0.9 * v_next - nets[1](x[0])[0]) ** 2
            loss = critic - td * torch.log_softmax(nets[0](x[0]), 0)[keys].sum()
        params = [p for net in nets for p in net.parameters()]
        opt = torch.optim.Adam(params, lr=0.003)
        opt.zero_grad()
        loss.backward()
        learn(learner.table, learner, gate.params(), 0, mask, reward, 0, terminal, seed_words(0))
        np.testing.assert_allclose(learner.grad, flat(nets, "grad"), rtol=1e-10, atol=1e-12)
        opt.step()
        np.testing.assert_allclose(learner.weights, flat(nets), rtol=1e-10, atol=1e-12)
        assert learner.counts[C_UPDATES] == 1


def test_backward_accumulates_scaled_gradients():
    """Two ``backward`` calls with scale 0.5 add half of each gradient (the replay minibatch's mean)."""
    gate = GateConfig(kind="dqn", layers=2, hidden=5)
    learner, _ = random_learner(gate, np.random.default_rng(1))
    grads = []
    for row, scale in ((0, 1.0), (0, 0.5)):
        learner.grad[:] = 0.0
        learner.acts[0, : learner.xs.shape[1]] = learner.xs[row]
        top = forward(learner.weights, 0, learner.sizes, 0, learner.acts)
        learner.delta[0, :N_KEYS] = np.arange(N_KEYS) - learner.acts[top, :N_KEYS]
        backward(learner.weights, 0, learner.sizes, 0, learner.acts, learner.delta, learner.grad, scale)
        grads.append(learner.grad.copy())
    np.testing.assert_allclose(grads[1], 0.5 * grads[0], rtol=1e-14)


# ---- one update of each kind, worked by hand -------------------------------------------------------------------
def linear_learner(kind: str, optimizer: str = "sgd"):
    """A linear (``layers = 0``) gate over the 8 context features at its episode start (all weights zero)."""
    gate = GateConfig(kind=kind, inputs="context", layers=0, lr=0.5, optimizer=optimizer, gamma=0.9)
    learner = new_learner(gate)
    start_episode(learner, seed_words(0), True, True)
    assert not learner.weights.any()  # the output layer starts at zero: every value 0, as a zeroed table
    f = np.zeros((1, N_FEATURES), dtype=np.float32)
    f[0, FEATURE_NAMES.index("hp_ratio")] = 0.5
    f[0, FEATURE_NAMES.index("enemy0_exists")] = 1.0
    gather(learner, f, 0, 0)
    gather(learner, f, 0, 1)
    return gate, learner


def test_dqn_single_update_by_hand():
    """Linear Q(x) = W^T x + b from zero, x = (hp 0.5, enemy 1, 0...), ACE credited, reward 2, not terminal:
    y = 2 + 0.9 * max Q(x') = 2; dL/dQ_ACE = 0 - 2 = -2, so SGD (lr 0.5) moves b_ACE by +1.0, W[hp, ACE] by
    +0.5 and W[enemy, ACE] by +1.0; nothing else moves, and Q(x, ACE) = 1 + 0.25 + 1 = 2.25 afterwards."""
    gate, learner = linear_learner("dqn")
    learn(learner.table, learner, gate.params(), 0, 1 << K["ACE"], 2.0, 0, False, seed_words(0))
    w = learner.weights
    W, b = w[: 8 * N_KEYS].reshape(8, N_KEYS), w[8 * N_KEYS :]
    assert b[K["ACE"]] == 1.0 and W[0, K["ACE"]] == 0.5 and W[1, K["ACE"]] == 1.0
    assert np.count_nonzero(w) == 3
    network_values(learner)
    assert learner.out[0, K["ACE"]] == 2.25 and np.count_nonzero(learner.out) == 1


def test_dqn_single_adam_update_moves_each_credited_weight_by_lr():
    """Adam's first step is lr * g / (|g| + eps) per weight (bias-corrected moments are g and g^2): 0.5 minus
    1e-8-sized terms for the three weights with a gradient, nothing for the others."""
    gate, learner = linear_learner("dqn", "adam")
    learn(learner.table, learner, gate.params(), 0, 1 << K["ACE"], 2.0, 0, True, seed_words(0))
    moved = learner.weights[np.flatnonzero(learner.weights)]
    np.testing.assert_allclose(moved, 0.5, rtol=1e-7)
    assert len(moved) == 3


def test_actor_critic_single_update_by_hand():
    """Linear critic and policy from zero: V = 0, pi uniform (1/7). Reward 2, terminal: delta = 2. The critic's
    SGD step (lr 0.5) adds 0.5 * delta * x: b_V = 1.0, W_V[hp] = 0.5, W_V[enemy] = 1.0. With CFE and ACE
    credited, the logits' gradient is -delta * (1[k credited] - 2/7): CFE's and ACE's biases rise by 0.5 * 2 *
    5/7, every other key's falls by 0.5 * 2 * 2/7; afterwards ACE and CFE are the likeliest keys."""
    gate, learner = linear_learner("actor_critic")
    mask = 1 << K["ACE"] | 1 << K["CFE"]
    learn(learner.table, learner, gate.params(), 0, mask, 2.0, 0, True, seed_words(0))
    w = learner.weights
    n_actor = 8 * N_KEYS + N_KEYS
    b_pi, critic = w[8 * N_KEYS : n_actor], w[n_actor:]
    assert critic[8] == 1.0 and critic[0] == 0.5 and critic[1] == 1.0 and np.count_nonzero(critic) == 3
    for k in range(N_KEYS):
        assert b_pi[k] == pytest.approx(5 / 7 if k in (K["ACE"], K["CFE"]) else -2 / 7, abs=1e-15)
    network_values(learner)
    assert set(np.argsort(learner.out[0])[-2:]) == {K["ACE"], K["CFE"]}
    assert learner.out[0].sum() == pytest.approx(1.0)


def test_replay_waits_for_a_batch_and_refreshes_the_target():
    """With a replay buffer the first ``batch - 1`` transitions only fill it; the target network stays at the
    episode's start weights until ``target_period`` steps were taken, then equals the online weights."""
    gate = GateConfig(kind="dqn", replay=8, batch=3, target_period=2, inputs="context", hidden=4)
    learner = new_learner(gate)
    rng = seed_words(5)
    start_episode(learner, rng, True, True)
    start = learner.weights.copy()
    learner.xs[:] = 0.3
    for _ in range(2):
        learn(learner.table, learner, gate.params(), 0, 1, 1.0, 0, False, rng)
    assert (learner.weights == start).all() and learner.counts[C_FILLED] == 2 and learner.counts[C_UPDATES] == 0
    learn(learner.table, learner, gate.params(), 0, 1, 1.0, 0, False, rng)
    assert learner.counts[C_UPDATES] == 1 and (learner.target == start).all() and (learner.weights != start).any()
    learn(learner.table, learner, gate.params(), 0, 1, 1.0, 0, False, rng)
    assert learner.counts[C_UPDATES] == 2 and (learner.target == learner.weights).all()


# ---- the fused path is the env-API shim -----------------------------------------------------------------------
@pytest.mark.parametrize("env_name", list(ENVS))
@pytest.mark.parametrize("gate_name", list(LEARNED))
def test_fused_equals_env_api_with_learned_gates(env_name, gate_name):
    spec = EpisodeSpec(**ENVS[env_name])
    gate = LEARNED[gate_name]
    env, fused = make_env(spec), FusedEvaluator(spec)
    for i, tree in enumerate(random_trees(5, seed=len(env_name)) + ["Selector2(Sequence2(CFE, ACE), ACB)"]):
        controller = BTController(tree, gate)
        a = controller.play(env, seed=2000 + i)
        b = fused.play(tree, gate, seed=2000 + i)
        assert result_fields(b) == result_fields(a), tree
        assert fused.weights.tobytes() == controller.weights.tobytes()


@pytest.mark.parametrize("kind", ["dqn", "actor_critic"])
def test_evaluate_tree_same_on_both_paths_with_carried_weights(kind):
    for tree in random_trees(4, seed=13):
        for rl in (GateConfig(kind=kind), GateConfig(kind=kind, carry_q=True)):
            c = Config(lam=0.3, episodes=2, rl=rl, env=EnvConfig(max_cycles=800))
            assert evaluate_tree(tree, c, 5) == evaluate_tree(tree, c.replace(fused=False), 5)


def test_the_learned_gates_learn_within_an_episode():
    """The weights an episode ends with differ from the drawn start, and the gate's draws depend on them: some
    tree plays differently from the same gate frozen at its start (lr tiny)."""
    spec = EpisodeSpec(max_cycles=1000)
    fused = FusedEvaluator(spec)
    for kind in ("dqn", "actor_critic"):
        gate = GateConfig(kind=kind, lr=0.05)
        frozen = GateConfig(kind=kind, lr=1e-12)
        differs = 0
        for i, tree in enumerate(random_trees(10, seed=3)):
            a = fused.play(tree, gate, seed=i)
            b = fused.play(tree, frozen, seed=i)
            differs += (a.total_reward, a.length) != (b.total_reward, b.length)
        assert differs > 0, kind


_INTERPRETED_LEARNED = """
import json, sys
from bt_gp import GateConfig
from bt_gp.evaluation.fused import FusedEvaluator
from microrts_env import EpisodeSpec
trees = json.loads(sys.argv[1])
out = []
fused = FusedEvaluator(EpisodeSpec(max_cycles=300))
for gate in (GateConfig(kind="dqn", epsilon=0.3), GateConfig(kind="dqn", replay=16, batch=2, target_period=5),
             GateConfig(kind="actor_critic", epsilon=0.3)):
    for i, tree in enumerate(trees):
        r = fused.play(tree, gate, seed=i)
        out.append([r.f_base, r.total_reward, r.components, r.length, r.winner, fused.weights.tolist()])
print(json.dumps(out))
"""


def test_learned_episodes_are_the_same_compiled_and_interpreted():
    runs = compiled_and_interpreted(_INTERPRETED_LEARNED, json.dumps(random_trees(2, seed=8)))
    assert json.loads(runs[0]) == json.loads(runs[1]) and len(json.loads(runs[0])) == 6


# ---- Baldwinian and Lamarckian ----------------------------------------------------------------------------------
@pytest.mark.parametrize("kind", ["dqn", "actor_critic"])
def test_an_evaluation_depends_on_its_tree_and_seed_alone(kind):
    """Baldwinian: the network is drawn afresh from each episode's seed, so the same (tree, seed) jobs give the
    same evaluations in any order, on the serial and the process backend, and through the env API."""
    config = Config(lam=0.3, rl=GateConfig(kind=kind), env=EnvConfig(max_cycles=600), episodes=2)
    jobs = [(tree, config, derive_seed(1, k)) for k, tree in enumerate(random_trees(6, seed=2))]
    jobs += jobs[:2]  # the same job twice, after others
    serial = SerialBackend().map(jobs)
    shuffled = list(range(len(jobs)))
    random.Random(4).shuffle(shuffled)
    again = dict(zip(shuffled, SerialBackend().map([jobs[i] for i in shuffled]), strict=True))
    pool = ProcessBackend(workers=2)
    try:
        parallel = pool.map(jobs)
    finally:
        pool.close()
    api = SerialBackend().map([(t, c.replace(fused=False), s) for t, c, s in jobs])
    assert serial == [again[i] for i in range(len(jobs))] == parallel == api
    assert serial[-2:] == serial[:2]
    assert len({json.dumps(e) for e in serial[:6]}) > 1


@pytest.mark.parametrize("kind", ["dqn", "actor_critic"])
def test_inherited_weights_continue_the_parents_episode(kind):
    """Lamarckian: the evaluation carries the weights its episode ended with (``n_weights`` floats); starting
    from them is the fused path's next episode without a reset (each episode's optimiser state starts afresh)."""
    gate = GateConfig(kind=kind, inherit_q=True)
    config = Config(lam=0.3, rl=gate, env=EnvConfig(max_cycles=500))
    fused = FusedEvaluator(EpisodeSpec(max_cycles=500))
    tree = "Selector2(Sequence2(CFE, ACE), ACB)"
    parent = evaluate_tree(tree, config, 7)
    assert len(parent.q_table) == gate.n_weights()
    fused.play(tree, gate, derive_seed(7, 0))
    assert tuple(fused.weights.tolist()) == parent.q_table
    child = evaluate_tree(tree, config, 8, q0=parent.q_table)
    continued = fused.play(tree, gate, derive_seed(8, 0), carry_q=True)
    assert (child.f_base, child.total_reward, child.length) == (
        continued.f_base,
        continued.total_reward,
        continued.length,
    )
    assert child.q_table == tuple(fused.weights.tolist())
    assert child == evaluate_tree(tree, config.replace(fused=False), 8, q0=parent.q_table)
    with pytest.raises(ValueError, match=f"weights of a {kind} gate with these settings are {gate.n_weights()}"):
        evaluate_tree(tree, config, 8, q0=[0.0] * 504)


# ---- settings ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "rl,message",
    [
        ({"kind": "ppo"}, "rl.kind must be one of ('tabular', 'dqn', 'actor_critic', 'patience'), got 'ppo'"),
        ({"kind": "dqn", "inputs": "pixels"}, "rl.inputs must be one of ('all', 'local', 'context')"),
        ({"kind": "dqn", "hidden": 0}, "rl.hidden must be in [1, 1024], got 0"),
        ({"kind": "dqn", "layers": 9}, "rl.layers must be in [0, 4], got 9"),
        ({"kind": "dqn", "lr": 0.0}, "rl.lr must be in (0, 1], got 0.0"),
        ({"kind": "dqn", "optimizer": "rmsprop"}, "rl.optimizer must be one of ('sgd', 'adam')"),
        ({"kind": "dqn", "replay": -1}, "rl.replay must be in [0, 100000]"),
        ({"kind": "dqn", "batch": 0}, "rl.batch must be in [1, 1024], got 0"),
        ({"kind": "dqn", "target_period": -5}, "rl.target_period must be >= 0"),
        ({"kind": "actor_critic", "replay": 100}, 'rl.replay and rl.target_period apply to rl.kind = "dqn" only'),
        ({"kind": "dqn", "hidden": 1.5}, "rl.hidden must be int, got 1.5"),
    ],
)
def test_bad_learned_gate_settings_are_clear_errors(rl, message):
    with pytest.raises(ConfigError) as e:
        Config.from_dict({"rl": rl})
    assert message in str(e.value) and "\n" not in str(e.value)


def test_kind_is_a_toml_key_and_a_set_override(tmp_path, run_command):
    for kind in KINDS:
        c = Config.from_toml("experiments/configs/paper.toml", [f"rl.kind={kind}"])
        assert c.rl.kind == kind and Config.from_dict(json.loads(json.dumps(c.to_dict()))) == c
        (tmp_path / "c.toml").write_text(c.to_toml())
        assert Config.from_toml(tmp_path / "c.toml") == c
    evolve = ["evolve", "--config", "experiments/configs/quick.toml"]
    one_generation = ["--set", "generations=1", "--set", "population=6", "--set", "elites=1", "--set", "backend=serial"]
    out = ["--out", tmp_path / "run", "--no-progress"]
    r = run_command("experiments", *evolve, "--set", "rl.kind=actor_critic", *one_generation, *out, timeout=600)
    assert r.returncode == 0, r.stderr
    assert Config.from_toml(tmp_path / "run" / "config.toml").rl.kind == "actor_critic"
    r = run_command("experiments", *evolve, "--set", "rl.kind=deep")
    assert r.returncode == 2 and "rl.kind must be one of" in r.stderr and "Traceback" not in r.stderr
