"""Writes the tiny rig and clips the runtime tests use (run it to regenerate them).

tiny.skel: root + spine + arm_l + arm_r (15 floats: root.tx ty tz, then rx ry rz of
each joint). Every clip is linear in time on root.tx, offset by a base value, so a
pose tells which clip plays and at which local time: root.tx = base + u for local
time u in [0, duration]. spine.rx holds the clip's constant "tag" angle, for blends.

    python tests/data/runtime/make_fixtures.py
"""
from pathlib import Path

HERE = Path(__file__).resolve().parent

SKEL = """balljoint root {
  offset 0 0 0
  pose 0 0 0
  balljoint spine {
    offset 0 0.5 0
    rotxlimit -1 1
    balljoint arm_l {
      offset 0.2 0.3 0
    }
    balljoint arm_r {
      offset -0.2 0.3 0
    }
  }
}
"""

#            name       base  duration extrapolation   tag (spine.rx)  arm_l.rz
CLIPS = [("ramp1", 0.0, 1.0, "constant", 0.1, 0.3),
         ("ramp2", 10.0, 2.0, "constant", 0.2, -0.3),
         ("ramp05", 20.0, 0.5, "constant", 0.3, 0.0),
         ("loop1", 30.0, 1.0, "cycle", 0.4, 0.6),
         ("loop2", 40.0, 2.0, "cycle", 0.5, 0.9),
         ("short", 50.0, 0.25, "constant", 0.6, 0.0),
         # durations that never fall on a 30/60/240 fps frame boundary
         ("odd37", 60.0, 0.37, "constant", 0.7, 0.1),
         ("odd61", 70.0, 0.61, "constant", 0.8, 0.2),
         ("odd29", 80.0, 0.29, "constant", 0.9, 0.4)]
NUM = 15


def anim(base: float, duration: float, extrap: str, tag: float, arm: float) -> str:
    out = ["animation {", f"  range 0 {duration!r}", f"  numchannels {NUM}"]
    for c in range(NUM):
        out.append("  channel {")
        if c == 0:
            out += [f"    extrapolate {extrap} {extrap}", "    keys 2 {",
                    f"      0 {base!r} linear linear", f"      {duration!r} {base + duration!r} linear linear", "    }"]
        else:
            value = tag if c == 6 else arm if c == 11 else 0.0
            out += ["    extrapolate constant constant", "    keys 1 {", f"      0 {value!r} flat flat", "    }"]
        out.append("  }")
    out.append("}")
    return "\n".join(out) + "\n"


def main() -> None:
    (HERE / "tiny.skel").write_text(SKEL)
    clips = HERE / "clips"
    clips.mkdir(exist_ok=True)
    for name, base, d, ex, tag, arm in CLIPS:
        (clips / f"{name}.anim").write_text(anim(base, d, ex, tag, arm))


if __name__ == "__main__":
    main()
