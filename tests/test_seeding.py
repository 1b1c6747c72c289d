"""The seeding scheme: no two runs, and no two streams of a run, share a seed (mpac.seeding)."""

import random

import numpy as np
import pytest
import torch
from gymnasium.utils import seeding as gym_seeding

from mpac.config import compose_config
from mpac.errors import ConfigError
from mpac.seeding import BLOCK, MAX_SEED, STREAMS, RunSeeds
from mpac.train import train
from tests.demo_fixtures import write_demos

PREFERENCES = ("entropy", "conserve", "reference", "gail")

INT32_MAX = 2**31 - 1  # ale-py's seeds are int32; -1 means unseeded


def every_seed(seed: int) -> list[int]:
    """Every seed run ``seed`` can hand out, every index of every stream."""
    seeds = RunSeeds(seed)
    return [s for name, (_, size) in STREAMS.items() for s in seeds.many(name, size)]


def test_seeds_0_to_9_never_coincide():
    values = [s for seed in range(10) for s in every_seed(seed)]
    assert len(set(values)) == len(values) == 10 * sum(size for _, size in STREAMS.values())


def test_streams_tile_the_block_without_overlap():
    """The argument for every seed up to MAX_SEED: slots of one block are distinct and below
    BLOCK, so seed * BLOCK + slot is injective (division by BLOCK recovers both), and the
    largest seed's block still fits in ale-py's int32."""
    flat = [slot for first, size in STREAMS.values() for slot in range(first, first + size)]
    assert len(flat) == len(set(flat)) and min(flat) >= 0 and max(flat) < BLOCK
    assert (MAX_SEED + 1) * BLOCK - 1 <= INT32_MAX
    assert max(every_seed(MAX_SEED)) <= INT32_MAX
    assert max(every_seed(MAX_SEED - 1)) < min(every_seed(MAX_SEED))


def test_out_of_range_seeds_and_indices_are_refused():
    with pytest.raises(ValueError, match="seed must be in"):
        RunSeeds(MAX_SEED + 1)
    with pytest.raises(ValueError, match="train_envs has 128 seeds"):
        RunSeeds(0).many("train_envs", 129)
    with pytest.raises(ConfigError, match="seed must be in"):
        compose_config(["env=pendulum", f"seed={MAX_SEED + 1}"])


def test_torch_keeps_only_32_bits_of_a_seed():
    """Why the scheme is a block per seed, not hashes: torch's CPU generator ignores bit 32 on."""
    draw = [torch.rand(3, generator=torch.Generator().manual_seed(s)) for s in (1, 1 + 2**32)]
    assert torch.equal(*draw)


def test_ale_paper_resume_fits():
    """ALE re-seeds its 16 training envs at a resume, up to epoch 100 of the paper's budget."""
    first, size = STREAMS["resume_train_envs"]
    assert size >= 100 * 16


def seeds_reaching_generators(seed: int, demos, run_dir) -> list[tuple[str, int]]:
    """Every seed that reaches a generator while run ``seed`` (M-PAC with all four preferences)
    trains one epoch, evaluating before and after it: (consumer, seed) in order, for Python's,
    NumPy's and torch's global RNGs, every torch.Generator, and gymnasium's env generators."""
    seen: list[tuple[str, int]] = []

    def log(consumer: str, real):
        def logged(value=None, *args, **kwargs):
            if value is not None:  # None: an env's placeholder generator, made at construction
                seen.append((consumer, int(value)))
            return real(value, *args, **kwargs)

        return logged

    class LoggedGenerator(torch.Generator):
        def manual_seed(self, value):
            seen.append(("torch.Generator", int(value)))
            return super().manual_seed(value)

    cfg = compose_config(["env=pendulum", "algo=mpac", f"preferences=[{','.join(PREFERENCES)}]",
                          f"demos={demos}", "scale=smoke", "budget.epochs=1", f"seed={seed}",
                          "budget.eval_max_steps=2", "preferences.reference.bc_epochs=1",
                          "threads=1", f"run_dir={run_dir}", "progress=none"])  # fmt: skip
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(random, "seed", log("random.seed", random.seed))
        patch.setattr(np.random, "seed", log("np.random.seed", np.random.seed))
        patch.setattr(torch, "manual_seed", log("torch.manual_seed", torch.manual_seed))
        patch.setattr(torch, "Generator", LoggedGenerator)
        patch.setattr(gym_seeding, "np_random", log("env", gym_seeding.np_random))
        train(cfg)
    return seen


@pytest.fixture(scope="module")
def two_runs(tmp_path_factory) -> dict[int, list[tuple[str, int]]]:
    """The seeds reaching generators in runs of seeds 0 and 1 (made once for the tests below)."""
    folder = tmp_path_factory.mktemp("two_runs")
    demos = write_demos(folder, 200)
    return {seed: seeds_reaching_generators(seed, demos, folder / f"seed{seed}") for seed in (0, 1)}


def test_runs_reach_their_envs_with_distinct_seeds(two_runs):
    """Training env i gets train_envs seed i, the test env's sub-env i eval_envs seed i: no
    evaluation env starts from a training env's seed."""
    for seed, seen in two_runs.items():
        envs = [value for consumer, value in seen if consumer == "env"]
        assert envs[:8] == RunSeeds(seed).many("train_envs", 8)  # smoke: 8 envs, 3 episodes
        assert envs[8:] == RunSeeds(seed).many("eval_envs", 3)


def test_no_seed_reaches_two_generators_within_or_across_runs(two_runs):
    """What the seed table promises, checked where the seeds land: in two real runs (seeds 0
    and 1, every preference), the envs, samplers and initialisations each get their own seed,
    the same in no other generator of the run or of the other run."""
    for seed, seen in two_runs.items():
        consumers = {consumer for consumer, _ in seen}
        assert consumers == {"random.seed", "np.random.seed", "torch.manual_seed",
                             "torch.Generator", "env"}, consumers  # fmt: skip
        # 8 training and 3 evaluation envs; python and numpy; init, actions, eval_actions; and
        # GAIL's sampler and initialisation, the reference's initialisation and BC shuffles
        assert len(seen) >= 8 + 3 + 2 + 3 + 4, seen
        block = range(seed * BLOCK, (seed + 1) * BLOCK)
        assert all(value in block for _, value in seen), seen
    values = [value for seen in two_runs.values() for _, value in seen]
    assert len(set(values)) == len(values), sorted(values)
