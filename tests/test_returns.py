import torch

from mpac.returns import nstep_returns


def test_nstep_returns_by_hand():
    """Three envs, four steps, gamma 0.5.

    env 0: no episode end, bootstrap from V(s_T) = 8.
    env 1: terminates at t=1: R_1 = r_1 and R_0 = r_0 + g r_1; after it, a new episode.
    env 2: truncated at t=2 with V(final_obs) = 4: R_2 = r_2 + g * 4.
    """
    g = 0.5
    rewards = torch.tensor([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0], [4.0, 4.0, 4.0]])
    terminated = torch.zeros(4, 3, dtype=torch.bool)
    truncated = torch.zeros(4, 3, dtype=torch.bool)
    terminated[1, 1] = True
    truncated[2, 2] = True
    final_values = torch.zeros(4, 3)
    final_values[2, 2] = 4.0
    final_values[1, 1] = 100.0  # a terminated step's value must be ignored
    last_values = torch.tensor([8.0, 8.0, 8.0])

    got = nstep_returns(rewards, terminated, truncated, final_values, last_values, g)

    env0 = [1 + g * 2 + g**2 * 3 + g**3 * 4 + g**4 * 8, 2 + g * 3 + g**2 * 4 + g**3 * 8,
            3 + g * 4 + g**2 * 8, 4 + g * 8]  # fmt: skip
    env1 = [1 + g * 2, 2, 3 + g * 4 + g**2 * 8, 4 + g * 8]
    env2 = [1 + g * 2 + g**2 * (3 + g * 4), 2 + g * (3 + g * 4), 3 + g * 4, 4 + g * 8]
    expected = torch.tensor([env0, env1, env2]).T
    torch.testing.assert_close(got, expected)


def test_terminated_and_truncated_at_once_counts_as_terminated():
    rewards = torch.ones(1, 1)
    flag = torch.ones(1, 1, dtype=torch.bool)
    got = nstep_returns(rewards, flag, flag, torch.full((1, 1), 50.0), torch.full((1,), 9.0), 0.9)
    assert got.item() == 1.0
