"""How carrt's end of a Go-Explore exploration on Montezuma (a lost life read from RAM: byte 55's
death flag or the lives counter, `AtariGame.step`) compares with the reference's
(uber-research/go-explore, robustified/goexplore_py/montezuma_env.py `is_pixel_death`: no face
pixel, red 228, outside a transition screen, or only disconnected ones), step by step along 400
explorations of the reference's explorer (100 steps, repeat 0.95) from states met on the way.

    python experiments/atari_deaths.py
"""

import numpy as np

from carrt.games.atari import make_problem


def pixel_death(frame):
    f = frame[50:]
    face = set(zip(*np.where(f[:, :, 0] == 228), strict=True))
    if not face:
        transition = (
            np.sum(f[:, :, 0] == 0)
            + np.sum((f[:, :, 1] == 0) | (f[:, :, 1] == 28))
            + np.sum((f[:, :, 2] == 0) | (f[:, :, 2] == 136))
        ) == f.size
        return not transition
    for y, x in face:
        for dy, dx in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            if (y + dy, x + dx) in face:
                return False
    return True


env = {
    "id": "ALE/MontezumaRevenge-v5",
    "frameskip": 4,
    "repeat_action_probability": 0.0,
    "full_action_space": True,
    "max_frames_per_episode": 108000,
    "life_loss": "continues",
}
p = make_problem(env, {"name": "montezuma", "kind": "montezuma"}, 0)
sim = p.sim
rng = np.random.default_rng(0)
starts = [p.start]
same = only_ram = only_pix = 0
gaps = []
for _ in range(400):
    sim.restore(starts[int(rng.integers(len(starts)))])
    action = int(rng.integers(18))
    ram_at = pix_at = None
    lost0 = sim.lives_lost
    for k in range(100):
        if rng.random() >= 0.95:
            action = int(rng.integers(18))
        sim.step(action)
        if ram_at is None and sim.lives_lost > lost0:
            ram_at = k
        if pix_at is None and pixel_death(sim.frame()):
            pix_at = k
        if ram_at is None and pix_at is None and k % 10 == 9 and len(starts) < 300:
            starts.append(sim.snapshot())
        if ram_at is not None and pix_at is not None:
            break
    if ram_at is None and pix_at is None:
        continue
    if ram_at is None:
        only_pix += 1
    elif pix_at is None:
        only_ram += 1
    elif ram_at == pix_at:
        same += 1
    else:
        gaps.append(pix_at - ram_at)
print(
    f"explorations with a death: {same + len(gaps) + only_ram + only_pix}; same step: {same}; "
    f"RAM first: {sum(g > 0 for g in gaps)}, pixels first: {sum(g < 0 for g in gaps)} "
    f"(steps pixels minus RAM: {sorted(gaps)}); RAM only: {only_ram}; pixels only: {only_pix}"
)
