"""Train a PPO policy on the crane (stable-baselines3, CPU) and compare its return with the NFOC's.

The Gymnasium environment ``telecrane/TelescopicCrane-v0`` with ``observation="normalized"``
(docs/gym.md) and a short horizon; the policy's action is a residual on the nominal holding
input. The baseline is the NFOC at alpha = 1, run as a policy in the *same* environment: at each
control period (10 ms) its input is turned into the residual action ``(u - u_hold) / scale`` and
clipped to the action box like any policy's, so both returns are the environment's reward.

    pip install -e ".[gym,rl]"      # stable-baselines3; torch: pip install torch==2.13.0 (CPU)
    python examples/train_policy.py --timesteps 100000

Without stable-baselines3 the script says so and exits with status 2.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def nfoc_return(env_kwargs: dict, episodes: int) -> float:
    """Mean return of the NFOC (alpha = 1) acting through the environment's residual actions."""
    import gymnasium

    import telecrane.envs  # noqa: F401  (registers the environment)
    from telecrane.controllers import make_controller
    from telecrane.crane import CraneModel
    from telecrane.envs.crane_env import RESIDUAL_SCALE

    returns = []
    for ep in range(episodes):
        env = gymnasium.make("telecrane/TelescopicCrane-v0", **env_kwargs)
        _, info = env.reset(seed=ep)
        base = env.unwrapped
        Ts = base.control_period
        n = round(base.t_end / Ts)
        cc = make_controller("nfoc", alpha=1.0).compile(CraneModel(), base.ref, info["x"], Ts, n)
        u, inf = np.zeros(3), np.zeros(6)
        total, k, done = 0.0, 0, False
        x = info["x"]
        while not done:
            cc.step_fn(cc.params, cc.state, k, k * Ts, x, u, inf)
            a = np.clip((u - base.hold_input(x)) / RESIDUAL_SCALE, -1.0, 1.0)
            _, r, term, trunc, info = env.step(a.astype(np.float32))
            x, total, k, done = info["x"], total + r, k + 1, term or trunc
        returns.append(total)
        env.close()
    return float(np.mean(returns))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--timesteps", type=int, default=100_000, help="PPO training steps")
    ap.add_argument("--t-end", type=float, default=10.0, help="episode horizon [s]")
    ap.add_argument("--episodes", type=int, default=3, help="evaluation episodes")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument(
        "--raw-reward", action="store_true", help="train on the raw reward (no VecNormalize)"
    )
    args = ap.parse_args()
    try:
        from stable_baselines3 import PPO
        from stable_baselines3.common.evaluation import evaluate_policy
        from stable_baselines3.common.monitor import Monitor
        from stable_baselines3.common.vec_env import DummyVecEnv, VecNormalize
    except ImportError:
        print(
            "train_policy: needs stable-baselines3 (and torch); install them with "
            '`pip install -e ".[gym,rl]"` (torch: `pip install torch==2.13.0`).',
            file=sys.stderr,
        )
        return 2
    import gymnasium

    import telecrane.envs  # noqa: F401

    env_kwargs = {"t_end": args.t_end, "observation": "normalized", "disturbance": "none"}

    def make():
        return Monitor(gymnasium.make("telecrane/TelescopicCrane-v0", **env_kwargs))

    env = DummyVecEnv([make])
    if not args.raw_reward:  # the returns span 1e1 ... 1e3: PPO wants them scaled
        env = VecNormalize(env, norm_obs=False, norm_reward=True)
    model = PPO("MlpPolicy", env, seed=args.seed, verbose=0, device="cpu")
    t0 = time.perf_counter()
    model.learn(total_timesteps=args.timesteps)
    train_s = time.perf_counter() - t0
    eval_env = make()  # the raw reward: the number compared with the NFOC's
    ppo_mean, ppo_std = evaluate_policy(
        model, eval_env, n_eval_episodes=args.episodes, deterministic=True
    )
    nfoc = nfoc_return(env_kwargs, args.episodes)
    print(
        f"PPO after {args.timesteps} steps ({train_s:.0f} s of training): return "
        f"{ppo_mean:.3f} +- {ppo_std:.3f} over {args.episodes} episodes of {args.t_end:g} s"
    )
    print(f"NFOC (alpha = 1) through the same residual actions: return {nfoc:.3f}")
    print("(returns are negative costs: closer to 0 is better)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
