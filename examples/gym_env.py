"""Run a saturated PD policy for one episode of the Gymnasium crane environment (headless).

The policy acts on the observation only (tracking errors and rates of the actuated
coordinates) in the default residual action mode, where a zero action holds the crane; the
paper's wind pulse and actuator faults act on the plant. Run with::

    python examples/gym_env.py
"""

from __future__ import annotations

import time

import gymnasium
import numpy as np

import telecrane.envs  # noqa: F401  (registers "telecrane/TelescopicCrane-v0")


def pd_policy(obs: np.ndarray) -> np.ndarray:
    """a = -sat(Kp e + Kd de) on (phi, psi, q); gains give about 0.8 rad/s, critically damped."""
    e, dq = obs[:5], obs[5:10]
    kp = np.array([0.55, 2.2, 0.77])
    kd = np.array([1.4, 5.6, 1.9])
    return np.clip(-(kp * e[:3] + kd * dq[:3]), -1.0, 1.0).astype(np.float32)


def main() -> None:
    env = gymnasium.make("telecrane/TelescopicCrane-v0", disturbance="wind+faults")
    obs, info = env.reset(seed=0)
    ref = info["ref"]
    ret, n, t0 = 0.0, 0, time.perf_counter()
    while True:
        obs, reward, terminated, truncated, info = env.step(pd_policy(obs))
        ret += reward
        n += 1
        if terminated or truncated:
            break
    wall = time.perf_counter() - t0
    x = info["x"]
    print(f"status: {info['status']} after {n} steps (t = {info['t']:.2f} s, {wall:.2f} s wall)")
    print(f"return: {ret:.3f}")
    for i, (name, unit) in enumerate(
        [("phi", "rad"), ("psi", "rad"), ("q", "m"), ("s", "m"), ("theta", "rad")]
    ):
        print(f"  {name:>5}: final {x[i]: .5f} {unit:<3}  target {ref[i]: .5f}")
    env.close()


if __name__ == "__main__":
    main()
