"""Demonstration files: exact round trip, refusal of every kind of bad file (also through
``mpac.train``, before anything is written), the writer command, and the human recorder's saving
path driven by scripted key input."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch

from mpac.config import compose_config
from mpac.demos import ARRAYS, Demos, load_demos, make_demos, play_policy, save_demos
from mpac.demos import main as demos_main
from mpac.envs import EnvSpec, make_eval_env
from mpac.envs.atari import AtariVectorEnv
from mpac.errors import ConfigError
from mpac.expert import expert_overrides
from mpac.expert import main as expert_main
from mpac.networks import ActorCritic
from mpac.record import HumanRecorder, make_play_env, play_and_record, spec_of
from mpac.record import main as record_main
from mpac.train import main as train_main
from tests.demo_fixtures import PENDULUM, fixed_policy, save_checkpoint, write_demos

SPEC = EnvSpec(PENDULUM["env_id"], tuple(PENDULUM["obs_shape"]), "float32", PENDULUM["n_actions"])
EPISODE = 200  # Pendulum-v1's time limit


@pytest.fixture(scope="module")
def demo_file(tmp_path_factory) -> Path:
    """600 transitions (three episodes) of the fixed expert, written by mpac.demos."""
    return write_demos(tmp_path_factory.mktemp("demos"), 3 * EPISODE)


def test_round_trip_is_exact(demo_file, tmp_path):
    demos = load_demos(demo_file, SPEC)
    copy = tmp_path / "copy.npz"
    save_demos(demos, copy)
    again = load_demos(copy, SPEC)
    for name in ARRAYS:
        a, b = getattr(demos, name), getattr(again, name)
        assert a.dtype == b.dtype and a.shape == b.shape and np.array_equal(a, b), name
    assert again.meta == demos.meta
    # What was written is what was played: the same recording again, in memory.
    env = make_eval_env(compose_config(["env=pendulum", "algo=a2c"]).env, 1)
    played = play_policy(fixed_policy(), env, seed=0, transitions=len(demos), max_steps=1000)
    for name in ARRAYS:
        assert np.array_equal(played[name], getattr(demos, name)), name


def test_file_content_is_what_the_format_says(demo_file):
    demos = load_demos(demo_file, SPEC)
    meta = demos.meta
    assert (meta["env"], meta["env_id"], meta["seed"]) == ("pendulum", "Pendulum-v1", 0)
    assert meta["observation_space"] == {"shape": [3], "dtype": "float32"}
    assert meta["action_space"] == {"type": "Discrete", "n": 11}
    assert meta["source"]["kind"] == "policy" and len(meta["source"]["sha256"]) == 64
    assert demos.obs.shape == (3 * EPISODE, 3) and demos.obs.dtype == np.float32
    # Pendulum never terminates; its episodes are cut at 200 steps.
    assert not demos.terminated.any()
    assert np.flatnonzero(demos.episode_ends).tolist() == [EPISODE - 1, 2 * EPISODE - 1,
                                                          3 * EPISODE - 1]  # fmt: skip
    assert meta["episodes"] == 3 and meta["transitions"] == 3 * EPISODE
    sums = [demos.rewards[i * EPISODE : (i + 1) * EPISODE].sum() for i in range(3)]
    assert np.allclose(meta["episode_returns"], sums)
    assert np.all(demos.rewards <= 0) and np.all(demos.rewards >= -16.3)  # Pendulum's bounds


# -- bad files ------------------------------------------------------------------------------


def _rewrite(path: Path, out: Path, **changes) -> Path:
    """A copy of a demo file with arrays or metadata changed, written without a new checksum."""
    with np.load(path) as archive:
        data = {k: archive[k] for k in archive.files}
    meta = json.loads(data["meta"].tobytes())
    meta.update(changes.pop("meta", {}))
    data.update(changes)
    data["meta"] = np.frombuffer(json.dumps(meta).encode(), dtype=np.uint8)
    np.savez(out, **data)
    return out


def _truncated(src: Path, out: Path) -> Path:
    out.write_bytes(src.read_bytes()[: src.stat().st_size // 2])
    return out


def _flipped(src: Path, out: Path) -> Path:
    """The same arrays, one action changed, the archive otherwise intact (zip CRCs valid)."""
    with np.load(src) as archive:
        actions = archive["actions"].copy()
    actions[7] = (actions[7] + 1) % 11
    return _rewrite(src, out, actions=actions)


def _resaved(src: Path, out: Path, **meta) -> Path:
    """A valid file (its checksum recomputed) whose metadata says something else."""
    demos = load_demos(src)
    save_demos(replace(demos, meta={**demos.meta, **meta}), out)
    return out


BAD_FILES = {
    "missing": (lambda src, out: out, "does not exist"),
    "truncated": (_truncated, "truncated or corrupt"),
    "not_an_archive": (
        lambda src, out: out.write_text("obs,actions\n1,2\n") and out,
        "truncated or corrupt",
    ),  # fmt: skip
    "array_changed": (_flipped, "do not match the checksum"),
    "rows_cut": (
        lambda src, out: _rewrite(src, out, rewards=np.zeros(5, np.float32)),
        "rewards has 5 rows",
    ),  # fmt: skip
    "lacks_array": (lambda src, out: np.savez(out, obs=np.zeros(3)) or out, "lacks meta"),
    "other_version": (
        lambda src, out: _rewrite(src, out, meta={"version": 99}),
        "format version 99",
    ),  # fmt: skip
    "other_env": (
        lambda src, out: _resaved(src, out, env_id="Acrobot-v1"),
        "recorded on Acrobot-v1, but this run's env is Pendulum-v1",
    ),  # fmt: skip
    "other_actions": (
        lambda src, out: _resaved(src, out, action_space={"type": "Discrete", "n": 5}),
        "action space of 5 actions, but this run's env has 11",
    ),  # fmt: skip
    "other_obs": (
        lambda src, out: _resaved(src, out, observation_space={"shape": [4], "dtype": "float32"}),
        "observations float32(4,)",
    ),  # fmt: skip
}


@pytest.mark.parametrize("kind", sorted(BAD_FILES))
def test_bad_file_is_refused_with_a_message_naming_the_problem(kind, demo_file, tmp_path):
    make, phrase = BAD_FILES[kind]
    bad = make(demo_file, tmp_path / f"{kind}.npz")
    with pytest.raises(ConfigError) as caught:
        load_demos(bad, SPEC)
    message = str(caught.value)
    assert phrase in message and str(bad) in message and "\n" not in message


def test_demos_recorded_with_other_torques_are_refused_by_a_run_of_11(demo_file, tmp_path):
    """An action-space mismatch for real: a run with 5 torque bins cannot use 11-action demos."""
    run_dir = tmp_path / "run"
    rc = train_main(["env=pendulum", "env.torque_bins=5", "algo=mpac", "preferences=[reference]",
                     f"demos={demo_file}", f"run_dir={run_dir}", "scale=smoke",
                     "progress=none"])  # fmt: skip
    assert rc == 2 and not run_dir.exists()


@pytest.mark.parametrize("preference", ["reference", "gail"])
@pytest.mark.parametrize("kind", ["missing", "truncated", "other_env"])
def test_train_refuses_a_bad_file_before_writing(preference, kind, demo_file, tmp_path, capsys):
    bad = BAD_FILES[kind][0](demo_file, tmp_path / f"{kind}.npz")
    run_dir = tmp_path / "run"
    rc = train_main(["env=pendulum", "algo=mpac", f"preferences=[entropy,{preference}]",
                     f"demos={bad}", f"run_dir={run_dir}", "scale=smoke",
                     "progress=none"])  # fmt: skip
    err = capsys.readouterr().err.strip()
    assert rc == 2 and not run_dir.exists()
    assert len(err.splitlines()) == 1 and BAD_FILES[kind][1] in err


def test_train_without_a_demo_file_says_how_to_give_one(tmp_path, capsys):
    run_dir = tmp_path / "run"
    rc = train_main(["env=pendulum", "algo=mpac", "preferences=[gail]", f"run_dir={run_dir}",
                     "scale=smoke", "progress=none"])  # fmt: skip
    assert rc == 2 and not run_dir.exists() and "demos=<file>" in capsys.readouterr().err


def test_train_command_refuses_a_truncated_file_with_one_line(demo_file, tmp_path):
    """The real command line: exit status 2, one line on stderr, no run directory."""
    bad = _truncated(demo_file, tmp_path / "cut.npz")
    run_dir = tmp_path / "run"
    proc = subprocess.run(
        [sys.executable, "-m", "mpac.train", "env=pendulum", "algo=mpac",
         "preferences=[entropy,conserve,reference,gail]", f"demos={bad}",
         f"run_dir={run_dir}", "scale=smoke"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "truncated or corrupt" in lines[0] and str(bad) in lines[0]
    assert not run_dir.exists()


# -- the writer -----------------------------------------------------------------------------


def test_writer_records_whole_episodes_and_is_reproducible(tmp_path):
    policy = save_checkpoint(fixed_policy(), tmp_path / "expert.pt")
    outs = [tmp_path / f"{i}.npz" for i in range(2)]
    for out in outs:
        assert demos_main([f"policy={policy}", "episodes=2", "seed=3", f"out={out}"]) == 0
    first, second = (load_demos(out, SPEC) for out in outs)
    assert len(first) == 2 * EPISODE and first.meta["episodes"] == 2
    assert all(np.array_equal(getattr(first, k), getattr(second, k)) for k in ARRAYS)
    assert first.meta["seed"] == 3 and first.meta["env"] == "pendulum"  # env from the checkpoint


@pytest.mark.parametrize(
    "args, phrase",
    [
        (["transitions=10"], "missing policy"),
        (["policy={policy}", "transitions=10", "episodes=2", "out=x.npz"], "exactly one of"),
        (["policy={policy}", "transitions=0", "out=x.npz"], "transitions must be > 0"),
        (["policy={policy}", "transitions=10", "out=x.npz", "colour=red"], "unknown argument"),
        (["policy={policy}", "env=acrobot", "transitions=10", "out=x.npz"], "trained on"),
        (["policy=nope.pt", "transitions=10", "out=x.npz"], "does not exist"),
        # where the file cannot go: refused before the recording
        (["policy={policy}", "transitions=10", "out={tmp}"], "is a directory; name the .npz"),
        (["policy={policy}", "transitions=10", "out={policy}/x.npz"], "exists and is not a dir"),
    ],
)
def test_writer_refuses_bad_arguments(args, phrase, tmp_path, capsys):
    policy = save_checkpoint(fixed_policy(), tmp_path / "expert.pt")
    args = [a.format(policy=policy, tmp=tmp_path) for a in args]
    before = sorted(tmp_path.rglob("*"))
    assert demos_main(args) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and phrase in err
    assert sorted(tmp_path.rglob("*")) == before


def test_a_failed_write_leaves_the_old_file_whole(demo_file, tmp_path, monkeypatch):
    out = tmp_path / "demos.npz"
    out.write_bytes(demo_file.read_bytes())
    demos = load_demos(out)

    def broken(file, **arrays):
        file.write(b"PK\x03\x04 half an archive")
        raise OSError("disk full")

    monkeypatch.setattr(np, "savez_compressed", broken)
    with pytest.raises(OSError):
        save_demos(demos, out)
    assert out.read_bytes() == demo_file.read_bytes()
    assert [p.name for p in tmp_path.iterdir()] == ["demos.npz"]  # no temporary file left


# -- the human recorder ---------------------------------------------------------------------

PACMAN = "ALE/MsPacman-v5"
# ale-py's keys for Ms. Pac-Man: w up, d right, a left, s down (their pairs: the diagonals).
SCRIPT = [((), 0)] * 3 + [(("w",), 1)] * 4 + [(("d",), 2)] * 3 + [(("s", "a"), 8)] * 3


def _training_spec() -> EnvSpec:
    env = AtariVectorEnv(PACMAN, 1, training=True)
    try:
        return env.spec
    finally:
        env.close()


def test_recorder_saves_what_was_played_in_the_training_format(tmp_path):
    """The recorder's saving path, fed scripted actions the way gymnasium's play() calls it."""
    env = make_play_env(PACMAN, noop_max=0)
    recorder = HumanRecorder()
    obs = env.reset(seed=0)  # play() hands the callback reset()'s (obs, info) tuple
    expected_obs = []
    for _, action in SCRIPT:
        prev = obs
        obs, reward, terminated, truncated, info = env.step(action)
        expected_obs.append(prev[0] if isinstance(prev, tuple) else prev)
        recorder.callback(prev, obs, action, reward, terminated, truncated, info)
    out = tmp_path / "human.npz"
    save_demos(recorder.demos("ms_pacman", spec_of(env, PACMAN), 0, "script"), out)
    env.close()
    demos = load_demos(out, _training_spec())  # fits a Ms. Pac-Man training run
    assert demos.actions.tolist() == [a for _, a in SCRIPT]
    assert np.array_equal(demos.obs, np.stack(expected_obs))
    assert demos.meta["source"] == {"kind": "human", "player": "script",
                                    "tool": "gymnasium.utils.play"}  # fmt: skip
    assert demos.episode_ends.tolist() == [False] * (len(SCRIPT) - 1) + [True]


def test_recorded_frames_equal_the_training_envs(tmp_path):
    """What a person sees and saves is what the agent sees: the same frames, step for step."""
    play_env = make_play_env(PACMAN, noop_max=0)
    agent_env = AtariVectorEnv(PACMAN, 1, training=False, noop_max=0)
    obs, _ = play_env.reset(seed=0)
    agent_obs = agent_env.reset([0])
    rng = np.random.default_rng(0)
    for _ in range(40):
        assert np.array_equal(obs, agent_obs[0])
        action = int(rng.integers(play_env.action_space.n))
        obs, *_ = play_env.step(action)
        agent_obs = agent_env.step(np.array([action])).obs
    play_env.close()
    agent_env.close()


def test_recorder_through_gymnasium_play_with_scripted_keys(tmp_path, monkeypatch):
    """The real play() loop, headless: key presses posted as pygame events, then a quit."""
    pygame = pytest.importorskip("pygame")
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")
    env = make_play_env(PACMAN, noop_max=0)
    recorder = HumanRecorder()
    record = recorder.callback
    # play() reads the keys after each step: the keys for step i+1 are posted in step i's callback.
    plan = [keys for keys, _ in SCRIPT[1:]] + [None]

    def scripted(*args):
        record(*args)
        step = len(recorder.rows["actions"]) - 1
        previous = set(SCRIPT[step][0])
        keys = plan[step]
        if keys is None:
            pygame.event.post(pygame.event.Event(pygame.QUIT))
            return
        for key in previous - set(keys):
            pygame.event.post(pygame.event.Event(pygame.KEYUP, key=ord(key)))
        for key in set(keys) - previous:
            pygame.event.post(pygame.event.Event(pygame.KEYDOWN, key=ord(key)))

    recorder.callback = scripted
    play_and_record(env, recorder, seed=0, fps=1000, zoom=1)
    out = tmp_path / "human.npz"
    save_demos(recorder.demos("ms_pacman", spec_of(env, PACMAN), 0, "script"), out)
    demos = load_demos(out, _training_spec())
    assert demos.actions.tolist() == [a for _, a in SCRIPT]


def test_recorder_stops_after_the_episodes_asked_for():
    stops = []
    recorder = HumanRecorder(episodes=2, stop=lambda: stops.append(True))
    obs = np.zeros((4, 84, 84), np.uint8)
    for t in range(9):
        recorder.callback(obs, obs, 1, 0.0, t in (2, 5, 8), False, {})
    assert stops == [True, True] and recorder.finished_episodes == 3


def test_make_demos_marks_the_end_of_a_recording(tmp_path):
    demos = make_demos(np.zeros((4, 3), np.float32), np.arange(4), np.ones(4), np.zeros(4, bool),
                       np.zeros(4, bool), env="pendulum", spec=SPEC, source={"kind": "test"},
                       seed=None)  # fmt: skip
    assert isinstance(demos, Demos) and demos.episode_ends.tolist() == [False] * 3 + [True]
    assert demos.meta["episodes"] == 1 and demos.meta["episode_returns"] == [4.0]
    with zipfile.ZipFile(_save(demos, tmp_path / "d.npz")) as archive:  # no pickled objects
        assert sorted(archive.namelist()) == sorted(f"{k}.npy" for k in ("meta", *ARRAYS))


def _save(demos: Demos, path: Path) -> Path:
    save_demos(demos, path)
    return path


def test_writer_on_ale_records_uint8_frame_stacks_that_fit_a_training_run(tmp_path):
    torch.manual_seed(0)
    policy = ActorCritic("cnn", (4, 84, 84), 9)
    meta = {"env": "ms_pacman", "env_id": PACMAN, "network": "cnn", "obs_shape": [4, 84, 84],
            "n_actions": 9, "seed": 0}  # fmt: skip
    torch.save({"meta": meta, "policy": policy.state_dict()}, tmp_path / "policy.pt")
    out = tmp_path / "pacman.npz"
    assert demos_main([f"policy={tmp_path / 'policy.pt'}", "episodes=2", "max_steps=15",
                       f"out={out}"]) == 0  # fmt: skip
    demos = load_demos(out, _training_spec())
    assert demos.obs.dtype == np.uint8 and demos.obs.shape == (30, 4, 84, 84)
    assert np.flatnonzero(demos.episode_ends).tolist() == [14, 29]  # cut by the cap
    assert not demos.terminated.any() and demos.meta["source"]["max_steps"] == 15


# -- the expert -----------------------------------------------------------------------------


def test_expert_is_a2c():
    assert expert_overrides(["env=pendulum", "seed=3"]) == [
        "algo=a2c", "preferences=[]", "env=pendulum", "seed=3"
    ]  # fmt: skip
    assert expert_overrides(["env=cartpole"]) == ["algo=a2c", "preferences=[]", "env=cartpole"]
    with pytest.raises(ValueError, match="trains A2C"):
        expert_overrides(["env=pendulum", "algo=mpac"])


def test_expert_checkpoint_feeds_the_writer(tmp_path):
    """The whole chain at smoke scale: train an expert, record it, load what was recorded."""
    run_dir = tmp_path / "expert"
    assert expert_main(["env=pendulum", "scale=smoke", f"run_dir={run_dir}",
                        "progress=none"]) == 0  # fmt: skip
    summary = json.loads((run_dir / "summary.json").read_text())
    assert summary["algo"] == "a2c" and summary["preferences"] == []
    out = tmp_path / "demos.npz"
    assert demos_main([f"policy={run_dir / 'policy.pt'}", "transitions=50", f"out={out}"]) == 0
    demos = load_demos(out, SPEC)
    assert len(demos) == 50 and demos.meta["source"]["trained_seed"] == 0


def test_recorder_refuses_to_start_without_a_display(tmp_path, monkeypatch, capsys):
    for name in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.setattr(sys, "platform", "linux")
    out = tmp_path / "human.npz"
    assert record_main(["env=ms_pacman", f"out={out}"]) == 2
    assert "no display" in capsys.readouterr().err and not out.exists()
