"""Demonstration files: the format, a validating loader, and a writer that runs a saved policy.

Write one: ``python -m mpac.demos policy=<run_dir>/policy.pt env=pendulum seed=0
transitions=10000 out=demos/pendulum.npz`` (or ``episodes=6`` for whole games, as the paper's
Ms. Pac-Man demonstrations). Optional: ``greedy=true`` (argmax actions instead of sampling),
``max_steps=<n>`` (a cap per episode, default the env's evaluation cap), and ``env.*`` overrides
(``env.torque_bins=5``). The file is written atomically; bad input exits with status 2 and one line.

Format, version 1: a NumPy ``.npz`` archive (zip, no pickled objects) holding, for ``n``
transitions in the order they were played,

- ``obs`` (n, *obs_shape): the observation the action was taken in, exactly as the policy sees it
  (float32 for classic control; uint8 84x84 frame stacks for ALE);
- ``actions`` (n,) int64: the discrete action, an index into the env's action set;
- ``rewards`` (n,) float32: the env's raw (unclipped) reward for that transition;
- ``terminated`` (n,) bool: the episode reached a terminal state at this transition;
- ``episode_ends`` (n,) bool: the episode ended here (terminated, cut by a time limit, or the
  recording stopped), so the next transition starts a new episode; the last is always true;
- ``meta``: UTF-8 JSON as a uint8 array, with ``format`` ("mpac-demos"), ``version``, ``env``,
  ``env_id``, ``observation_space`` ({shape, dtype}), ``action_space`` ({type: Discrete, n}),
  ``source`` (what played: the policy file and its sha256, or ``human``), ``seed``, ``transitions``,
  ``episodes``, ``episode_returns``, ``created_at``, and ``sha256``: a digest of the five arrays
  (name, dtype, shape and bytes, in the order above), so that a damaged file is caught.

:func:`load_demos` refuses, with a :class:`mpac.errors.ConfigError` naming the problem, a
missing file, one that is truncated or corrupt, one of another format version, and one whose env,
observation space or action space differs from the run's.
"""

from __future__ import annotations

import hashlib
import json
import re
import sys
import zipfile
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import torch

from mpac.envs import EnvSpec, VectorEnv
from mpac.errors import ConfigError
from mpac.runio import atomic_write, file_sha256, folder_problem
from mpac.seeding import RunSeeds

FORMAT = "mpac-demos"
VERSION = 1
ARRAYS = ("obs", "actions", "rewards", "terminated", "episode_ends")
DTYPES = {"actions": np.int64, "rewards": np.float32, "terminated": np.bool_,
          "episode_ends": np.bool_}  # fmt: skip


@dataclass
class Demos:
    """A set of demonstration transitions and what they were recorded on."""

    obs: np.ndarray
    actions: np.ndarray
    rewards: np.ndarray
    terminated: np.ndarray
    episode_ends: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def __len__(self) -> int:
        return len(self.actions)

    def arrays(self) -> dict[str, np.ndarray]:
        return {name: getattr(self, name) for name in ARRAYS}

    def episode_returns(self) -> list[float]:
        """Return of each episode, in order (the last one may have been cut by the recording)."""
        ends = np.flatnonzero(self.episode_ends)
        starts = np.concatenate([[0], ends[:-1] + 1])
        return [float(self.rewards[s : e + 1].sum()) for s, e in zip(starts, ends, strict=True)]


def digest(arrays: dict[str, np.ndarray]) -> str:
    """sha256 over the arrays' names, dtypes, shapes and bytes: any change of content shows."""
    h = hashlib.sha256()
    for name in ARRAYS:
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def make_demos(
    obs: np.ndarray,
    actions: np.ndarray,
    rewards: np.ndarray,
    terminated: np.ndarray,
    episode_ends: np.ndarray,
    *,
    env: str,
    spec: EnvSpec,
    source: dict[str, Any],
    seed: int | None,
) -> Demos:
    """Assemble a :class:`Demos` with its metadata; the recording's end closes the last episode."""
    ends = np.asarray(episode_ends, dtype=np.bool_).copy()
    if len(ends):
        ends[-1] = True
    demos = Demos(
        np.ascontiguousarray(obs, dtype=np.dtype(spec.obs_dtype)),
        np.asarray(actions, dtype=np.int64),
        np.asarray(rewards, dtype=np.float32),
        np.asarray(terminated, dtype=np.bool_),
        ends,
    )
    demos.meta = {
        "format": FORMAT,
        "version": VERSION,
        "env": env,
        "env_id": spec.env_id,
        "observation_space": {"shape": list(spec.obs_shape), "dtype": spec.obs_dtype},
        "action_space": {"type": "Discrete", "n": spec.n_actions},
        "source": source,
        "seed": seed,
        "transitions": len(demos),
        "episodes": int(ends.sum()),
        "episode_returns": demos.episode_returns(),
        "created_at": datetime.now(UTC).isoformat(timespec="seconds"),
    }
    return demos


def save_demos(demos: Demos, path: str | Path) -> None:
    """Write ``demos`` to ``path`` atomically (a reader sees the old file or the whole new one)."""
    arrays = demos.arrays()
    meta = {**demos.meta, "sha256": digest(arrays)}
    meta_bytes = np.frombuffer(json.dumps(meta, sort_keys=True).encode(), dtype=np.uint8)
    atomic_write(path, lambda f: np.savez_compressed(f, meta=meta_bytes, **arrays), mode="wb")


def load_demos(path: str | Path | None, spec: EnvSpec | None = None) -> Demos:
    """Read and check a demonstration file; with ``spec``, also that it fits the run's env.

    Raises ConfigError with a one-line message naming the file and the problem.
    """
    if path is None or str(path) == "":
        raise ConfigError(
            "no demonstration file given; pass demos=<file> (see python -m mpac.demos)"
        )
    path = Path(path)
    where = f"demonstration file {path}"
    if not path.exists():
        raise ConfigError(f"{where} does not exist")
    if not path.is_file():
        raise ConfigError(f"{where} is not a file")
    try:
        with np.load(path, allow_pickle=False) as archive:
            missing = [k for k in ("meta", *ARRAYS) if k not in archive.files]
            if missing:
                raise ConfigError(f"{where} is not an {FORMAT} file: it lacks {', '.join(missing)}")
            raw = {k: archive[k] for k in ("meta", *ARRAYS)}
    except ConfigError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as exc:
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"{where} is truncated or corrupt ({detail})") from exc
    try:
        meta = json.loads(raw.pop("meta").tobytes().decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ConfigError(f"{where} is corrupt: its metadata is not valid JSON") from exc
    if not isinstance(meta, dict) or meta.get("format") != FORMAT:
        raise ConfigError(f"{where} is not an {FORMAT} file (metadata format field missing)")
    if meta.get("version") != VERSION:
        raise ConfigError(
            f"{where} has format version {meta.get('version')}; this code reads version {VERSION}"
        )
    _check_arrays(raw, meta, where)
    demos = Demos(**raw, meta=meta)
    if spec is not None:
        check_fits(demos, spec, where)
    return demos


def _check_arrays(raw: dict[str, np.ndarray], meta: dict[str, Any], where: str) -> None:
    n = meta.get("transitions")
    for name in ARRAYS:
        if len(raw[name]) != n:
            raise ConfigError(
                f"{where} is truncated or corrupt: {name} has {len(raw[name])} rows, "
                f"its metadata says {n}"
            )
    if n == 0:
        raise ConfigError(f"{where} holds no transitions")
    for name, dtype in DTYPES.items():
        if raw[name].dtype != dtype or raw[name].ndim != 1:
            raise ConfigError(f"{where} is corrupt: {name} is {raw[name].dtype}{raw[name].shape}")
    if digest(raw) != meta.get("sha256"):
        raise ConfigError(f"{where} is corrupt: its contents do not match the checksum it carries")


def check_fits(demos: Demos, spec: EnvSpec, where: str = "demonstration file") -> None:
    """Refuse demonstrations recorded on another env, observation space or action space."""
    meta = demos.meta
    if meta["env_id"] != spec.env_id:
        raise ConfigError(
            f"{where} was recorded on {meta['env_id']}, but this run's env is {spec.env_id}"
        )
    obs_space = meta["observation_space"]
    if tuple(obs_space["shape"]) != tuple(spec.obs_shape) or obs_space["dtype"] != spec.obs_dtype:
        raise ConfigError(
            f"{where} has observations {obs_space['dtype']}{tuple(obs_space['shape'])}, but this "
            f"run's env gives {spec.obs_dtype}{tuple(spec.obs_shape)}"
        )
    n_actions = meta["action_space"]["n"]
    if n_actions != spec.n_actions:
        raise ConfigError(
            f"{where} has an action space of {n_actions} actions, but this run's env has "
            f"{spec.n_actions}"
        )
    if demos.actions.min() < 0 or demos.actions.max() >= n_actions:
        raise ConfigError(f"{where} is corrupt: an action lies outside 0..{n_actions - 1}")


# -- demonstration batches, for the preferences that learn from them ----------------------


def demo_tensors(demos: Demos, device: torch.device) -> tuple[torch.Tensor, torch.Tensor]:
    return torch.from_numpy(demos.obs).to(device), torch.from_numpy(demos.actions).to(device)


class DemoSampler:
    """Uniform minibatches of demonstrated (s, a), from a generator seeded by ``seed``."""

    def __init__(self, demos: Demos, device: torch.device, seed: int):
        self.obs, self.actions = demo_tensors(demos, device)
        self.generator = torch.Generator().manual_seed(seed)

    def sample(self, size: int) -> tuple[torch.Tensor, torch.Tensor]:
        idx = torch.randint(len(self.actions), (size,), generator=self.generator)
        idx = idx.to(self.actions.device)
        return self.obs[idx], self.actions[idx]


# -- recording a saved policy ---------------------------------------------------------------


@torch.no_grad()
def play_policy(
    policy: torch.nn.Module,
    env: VectorEnv,
    *,
    seed: int,
    transitions: int | None = None,
    episodes: int | None = None,
    max_steps: int = 1_000_000,
    greedy: bool = False,
) -> dict[str, np.ndarray]:
    """Run ``policy`` in a one-env ``env`` for ``transitions`` steps or ``episodes`` whole episodes.

    Actions are sampled (or, greedy, the argmax) from the ``demo_actions`` stream of ``seed``,
    the env seeded from its ``demo_env`` stream (:mod:`mpac.seeding`), so a recording is
    reproducible. An episode reaching ``max_steps`` is cut there.
    """
    if (transitions is None) == (episodes is None):
        raise ValueError("give exactly one of transitions or episodes")
    if env.num_envs != 1:
        raise ValueError(f"play_policy records one env, got {env.num_envs}")
    seeds = RunSeeds(seed)
    generator = seeds.generator("demo_actions")
    policy.eval()
    obs = env.reset(seeds=seeds.many("demo_env", 1))
    rows: dict[str, list] = {name: [] for name in ARRAYS}
    steps_in_episode = finished = 0
    while True:
        logits = policy.logits(torch.as_tensor(obs)).float()
        if greedy:
            action = logits.argmax(-1)
        else:
            action = torch.multinomial(logits.softmax(-1), 1, generator=generator)[:, 0]
        step = env.step(action.numpy())
        steps_in_episode += 1
        over = bool(step.episode_done[0]) or steps_in_episode >= max_steps
        rows["obs"].append(obs[0].copy())
        rows["actions"].append(int(action[0]))
        rows["rewards"].append(float(step.reward[0]))
        rows["terminated"].append(bool(step.terminated[0]) and bool(step.episode_done[0]))
        rows["episode_ends"].append(over)
        obs = step.obs
        if over and not bool(step.episode_done[0]):
            obs = env.reset()  # cut by the cap: start a fresh episode
        if over:
            steps_in_episode, finished = 0, finished + 1
        if transitions is not None and len(rows["actions"]) >= transitions:
            break
        if episodes is not None and finished >= episodes:
            break
    return {name: np.asarray(values) for name, values in rows.items()}


def load_policy(path: str | Path) -> tuple[torch.nn.Module, dict[str, Any]]:
    """The ActorCritic of a training checkpoint (``policy.pt``) and its ``meta``."""
    from mpac.networks import ActorCritic

    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"policy checkpoint {path} does not exist")
    try:
        state = torch.load(path, map_location="cpu", weights_only=True)
        meta = state["meta"]
        policy = ActorCritic(meta["network"], tuple(meta["obs_shape"]), int(meta["n_actions"]),
                              shared=meta.get("shared_trunk", True))  # fmt: skip
        policy.load_state_dict(state["policy"])
    except Exception as exc:  # torch raises many kinds for a bad file
        detail = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(f"policy checkpoint {path} cannot be read ({detail})") from exc
    return policy, meta


def record_policy(
    policy_path: str | Path,
    env_overrides: list[str],
    *,
    seed: int,
    transitions: int | None = None,
    episodes: int | None = None,
    greedy: bool = False,
    max_steps: int | None = None,
) -> Demos:
    """Play a saved policy on the env of its checkpoint (or the one named) and collect demos."""
    from mpac.config import compose_config  # lazily: mpac.config imports the preferences
    from mpac.envs import make_eval_env

    policy, meta = load_policy(policy_path)
    if not any(o.startswith("env=") for o in env_overrides):
        env_overrides = [f"env={meta['env']}", *env_overrides]
    cfg = compose_config(["algo=a2c", "preferences=[]", *env_overrides])
    env = make_eval_env(cfg.env, 1)
    spec = env.spec
    if (spec.env_id, list(spec.obs_shape), spec.n_actions) != (
        meta["env_id"], list(meta["obs_shape"]), meta["n_actions"]
    ):  # fmt: skip
        raise ConfigError(
            f"policy checkpoint {policy_path} was trained on {meta['env_id']} with "
            f"{meta['n_actions']} actions, not on {spec.env_id} with {spec.n_actions}"
        )
    cap = max_steps if max_steps is not None else int(cfg.budget.eval_max_steps)
    try:
        arrays = play_policy(policy, env, seed=seed, transitions=transitions,
                             episodes=episodes, max_steps=cap, greedy=greedy)  # fmt: skip
    finally:
        env.close()
    source = {"kind": "policy", "path": str(policy_path), "sha256": file_sha256(policy_path),
              "trained_seed": meta.get("seed"), "greedy": greedy, "max_steps": cap}  # fmt: skip
    return make_demos(**arrays, env=cfg.env.name, spec=spec, source=source, seed=seed)


# -- the command line -----------------------------------------------------------------------

KNOWN = ("policy", "env", "seed", "transitions", "episodes", "out", "greedy", "max_steps")


def parse_args(args: list[str]) -> tuple[dict[str, str], list[str]]:
    """``key=value`` arguments of the writer, and the ``env.*`` overrides passed through."""
    options: dict[str, str] = {}
    env_overrides: list[str] = []
    for arg in args:
        match = re.match(r"^([A-Za-z_][\w.]*)=(.*)$", arg)
        if not match:
            raise ConfigError(f"expected key=value, got {arg!r}")
        key, value = match.groups()
        if key.startswith("env."):
            env_overrides.append(arg)
        elif key in KNOWN:
            options[key] = value
        else:
            raise ConfigError(f"unknown argument {key!r}; known: {', '.join(KNOWN)}, env.*")
    for key in ("policy", "out"):
        if key not in options:
            raise ConfigError(f"missing {key}=<...>")
    if ("transitions" in options) == ("episodes" in options):
        raise ConfigError("give exactly one of transitions=<n> or episodes=<n>")
    out = Path(options["out"])
    if out.is_dir():
        raise ConfigError(f"out={out} is a directory; name the .npz file to write")
    if problem := folder_problem(out.parent):  # before the recording, not after it
        raise ConfigError(f"out={out}: {out.parent} {problem}")
    if "env" in options:
        env_overrides.insert(0, f"env={options['env']}")
    return options, env_overrides


def _int(options: dict[str, str], key: str, default: int | None = None) -> int | None:
    if key not in options:
        return default
    try:
        return int(options[key])
    except ValueError:
        raise ConfigError(f"{key} must be an integer, got {options[key]!r}") from None


def _positive_int(options: dict[str, str], key: str) -> int | None:
    value = _int(options, key)
    if value is not None and value <= 0:
        raise ConfigError(f"{key} must be > 0, got {value}")
    return value


def main(argv: list[str] | None = None) -> int:
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if args else 2
    try:
        options, env_overrides = parse_args(args)
        greedy = options.get("greedy", "false").lower()
        if greedy not in ("true", "false"):
            raise ConfigError(f"greedy must be true or false, got {options['greedy']!r}")
        demos = record_policy(
            options["policy"],
            env_overrides,
            seed=_int(options, "seed", 0),
            transitions=_positive_int(options, "transitions"),
            episodes=_positive_int(options, "episodes"),
            greedy=greedy == "true",
            max_steps=_positive_int(options, "max_steps"),
        )
        save_demos(demos, options["out"])
    except (ConfigError, ValueError) as exc:
        print(f"mpac.demos: error: {exc}", file=sys.stderr)
        return 2
    returns = demos.meta["episode_returns"]
    print(
        f"wrote {options['out']}: {len(demos)} transitions, {len(returns)} episodes, "
        f"mean episode return {np.mean(returns):.2f}"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
