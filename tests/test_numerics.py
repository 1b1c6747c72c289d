"""How a run executes, as against what it computes: precision by machine, what a run records of
its machine, the RNG states a checkpoint carries, which optimiser steps which parameters, and the
env deciding the order of acting and stepping."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

import mpac.learner
import mpac.runio
from mpac.config import compose_config, config_hash
from mpac.identity import manifest
from mpac.learner import load_rng_states, pick_precision, rng_states
from mpac.runio import native_bf16
from mpac.trainer import EpochStats, Trainer
from tests.conftest import run_training
from tests.demo_fixtures import write_demos

CPU = torch.device("cpu")


# -- precision follows the machine --------------------------------------------------------------
@pytest.mark.parametrize(
    ("flags", "cap", "native"),
    [
        ("fpu sse2 avx2 avx512f avx512_bf16", None, True),
        ("fpu sse2 avx2 amx_bf16 amx_tile", "AVX512_CORE_AMX", True),
        ("fpu sse2 avx2 avx512f avx512_bf16", "AVX2", False),  # oneDNN held below bf16
        ("fpu sse2 avx2 avx512f avx512_bf16", "avx512_core", False),
        ("fpu sse2 avx2 avx512f", None, False),  # AVX-512 without bf16: emulated
        ("", None, False),  # no /proc/cpuinfo
    ],
)
def test_native_bf16_needs_the_instructions_and_onednn_allowed_to_use_them(
    monkeypatch, flags, cap, native
):
    monkeypatch.setattr(mpac.runio, "cpu_fields", lambda: {"flags": flags} if flags else {})
    monkeypatch.delenv("DNNL_MAX_CPU_ISA", raising=False)
    if cap is None:
        monkeypatch.delenv("ONEDNN_MAX_CPU_ISA", raising=False)
    else:
        monkeypatch.setenv("ONEDNN_MAX_CPU_ISA", cap)
    assert native_bf16() is native


@pytest.mark.parametrize("native", [True, False])
def test_auto_precision_is_bf16_for_the_cnn_only_where_bf16_is_native(monkeypatch, native):
    monkeypatch.setattr(mpac.learner, "native_bf16", lambda: native)
    assert pick_precision("auto", CPU, "cnn") == ("bf16" if native else "fp32")
    assert pick_precision("auto", CPU, "mlp") == "fp32"  # the MLPs gain nothing from bf16
    for forced in ("fp32", "bf16"):  # a user's choice stands on any machine
        assert pick_precision(forced, CPU, "cnn") == forced


def test_ale_defaults_to_auto_and_a_run_records_what_it_computed_in(monkeypatch):
    cfg = compose_config(["env=pong", "scale=smoke", "run_dir=unused"])
    assert cfg.precision == "auto"
    monkeypatch.setattr(mpac.learner, "native_bf16", lambda: False)
    trainer = Trainer(cfg)
    assert trainer.precision == "fp32" and trainer.autocast.__class__.__name__ == "nullcontext"
    # channels-last in fp32 too: oneDNN's fp32 convolutions are faster so
    assert trainer.policy.trunk.net[0].weight.is_contiguous(memory_format=torch.channels_last)


def test_precision_is_no_part_of_a_runs_identity():
    base = ["env=pong", "algo=mpac", "seed=3", "scale=small"]
    made = {p: manifest("run", [*base, f"precision={p}"]) for p in ("auto", "fp32", "bf16")}
    assert len({m["identity"] for m in made.values()}) == 1
    hashes = {config_hash(compose_config([*base, f"precision={p}", "run_dir=x"]))
              for p in ("auto", "fp32", "bf16")}  # fmt: skip
    assert len(hashes) == 1
    # what it computes still is: another seed is another run
    assert manifest("run", [*base[:2], "seed=4", "scale=small"])["identity"] not in {
        m["identity"] for m in made.values()
    }


def test_a_resumed_run_keeps_the_precision_it_started_in(monkeypatch):
    overrides = ["env=pong", "algo=mpac", "scale=smoke", "run_dir=unused"]
    monkeypatch.setattr(mpac.learner, "native_bf16", lambda: True)
    started = Trainer(compose_config(overrides))
    assert started.precision == "bf16"
    state = started.state_dict()
    monkeypatch.setattr(mpac.learner, "native_bf16", lambda: False)  # another machine
    resumed = Trainer(compose_config(overrides))
    assert resumed.precision == "fp32"
    resumed.load_state_dict(state, epoch=1)
    assert resumed.precision == "bf16"
    weight = resumed.policy.trunk.net[0].weight
    assert weight.is_contiguous(memory_format=torch.channels_last)
    assert torch.equal(weight, started.policy.trunk.net[0].weight)


def test_a_run_names_its_cpu_model_simd_level_and_precision(tmp_path):
    run_training(tmp_path, "env=pendulum", "algo=a2c", "scale=smoke")
    summary = json.loads((tmp_path / "summary.json").read_text())
    machine = summary["machine"]
    assert machine["cpu_model"] and machine["cpu_model"] == (
        mpac.runio.cpu_fields().get("model name") or machine["cpu_model"]
    )
    assert machine["simd"] == torch.backends.cpu.get_cpu_capability()
    assert machine["native_bf16"] is native_bf16()
    assert summary["precision"] == "fp32"


# -- a checkpoint's RNG states --------------------------------------------------------------------
def test_a_checkpoint_carries_and_restores_the_cuda_generators(monkeypatch):
    """Actions are sampled on the GPU where a run trains there: its generators are part of the
    state a resume restores (emulated here: this test needs no GPU)."""
    saved = [torch.tensor([1, 2, 3], dtype=torch.uint8)]
    restored = []
    monkeypatch.setattr(torch.cuda, "is_available", lambda: True)
    monkeypatch.setattr(torch.cuda, "get_rng_state_all", lambda: saved)
    monkeypatch.setattr(torch.cuda, "set_rng_state_all", restored.append)
    generator = torch.Generator()
    states = rng_states(generator)
    assert states["cuda"] is saved
    load_rng_states(states, generator)
    assert restored == [saved]


# -- which optimiser steps which parameters -------------------------------------------------------
def test_the_policys_optimiser_owns_the_policy_and_the_heads_trained_with_it(tmp_path):
    demos = write_demos(tmp_path, 200)
    cfg = compose_config([
        "env=pendulum", "algo=mpac", "preferences=[entropy,conserve,reference,gail]",
        f"demos={demos}", "scale=smoke", "run_dir=unused", "preferences.reference.bc_epochs=1",
    ])  # fmt: skip
    trainer = Trainer(cfg)
    owned = {id(p) for group in trainer.optimizer.param_groups for p in group["params"]}
    gail, conserve = trainer.preferences["gail"], trainer.preferences["conserve"]
    expected = [*trainer.policy.parameters(), *gail.value_head.parameters()]
    assert owned == {id(p) for p in expected}
    assert not owned & {id(p) for p in gail.discriminator.parameters()}  # its own optimiser's
    disc = {id(p) for g in gail.disc_optimizer.param_groups for p in g["params"]}
    assert disc == {id(p) for p in gail.discriminator.parameters()}
    assert not owned & {id(p) for p in conserve.parameters()}  # the Polyak copy: no optimiser


# -- the env decides the order of acting and stepping ---------------------------------------------
def test_ale_groups_pipelined_by_the_env_collect_what_one_group_does():
    rollouts = []
    for groups in (1, 2):
        cfg = compose_config(["env=pong", "scale=smoke", "run_dir=unused",
                              f"env.env_groups={groups}", "precision=fp32"])  # fmt: skip
        trainer = Trainer(cfg)
        rollouts.append([trainer.collect(EpochStats()) for _ in range(3)])
        trainer.env.close()
    for one, two in zip(*rollouts, strict=True):
        for field in ("obs", "actions", "rewards", "terminated", "truncated", "last_obs"):
            a, b = getattr(one, field), getattr(two, field)
            assert torch.equal(a, b), field
    assert np.any(rollouts[0][-1].obs.numpy() != rollouts[0][0].obs.numpy())
