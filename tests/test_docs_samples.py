"""Sample outputs the docs show are what the code gives today.

- docs/poses-rigs-clips.md (review R6 B4: the samples had gone stale): each `$ graphrt
  inspect ../shared/data/…` line of the page is run and its output compared, line by
  line, with the lines the page shows under it (stderr for a failing command);
- docs/api.md's footstep filter (review R6 A1): the snippet, run as written over 10 s of
  graphs/character.yaml, keeps the counts the page gives."""
from __future__ import annotations

import re
import shlex
from pathlib import Path

import numpy as np
import pytest

import graphrt

from conftest import SHARED_DATA, shared_file
from graphrt.cli.main import main

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "poses-rigs-clips.md"
DOC_DATA = "../shared/data"


def samples() -> list[tuple[str, list[str]]]:
    """(command, expected lines) for every shown `graphrt inspect` of shared data."""
    out: list[tuple[str, list[str]]] = []
    fenced = False
    current: tuple[str, list[str]] | None = None
    for line in PAGE.read_text(encoding="utf-8").splitlines():
        if line.startswith("```"):
            fenced, current = not fenced, None
        elif not fenced:
            continue
        elif line.startswith("$ "):
            current = None
            if line.startswith(f"$ graphrt inspect {DOC_DATA}/"):
                current = (line[2:], [])
                out.append(current)
        elif current is not None and line.strip():
            current[1].append(line)
    return out


SAMPLES = samples()


def test_the_page_shows_inspect_samples():
    assert len(SAMPLES) >= 7, [c for c, _ in SAMPLES]


@pytest.mark.parametrize("command, expected", SAMPLES, ids=[c for c, _ in SAMPLES])
def test_inspect_sample_matches_the_command(command: str, expected: list[str], capsys):
    words = shlex.split(command.split("|")[0])
    head = re.search(r"\| head -(\d+)", command)
    for word in words:
        if word.startswith(DOC_DATA):
            shared_file(word[len(DOC_DATA) + 1:])                    # skips without the shared data
    argv = [str(SHARED_DATA) + w[len(DOC_DATA):] if w.startswith(DOC_DATA) else w for w in words[1:]]
    code = main(argv)
    captured = capsys.readouterr()
    text = (captured.out if code == 0 else captured.err).replace(str(SHARED_DATA), DOC_DATA)
    got = [line for line in text.splitlines() if line.strip()]
    if head:
        got = got[:int(head.group(1))]
    assert got == expected


def test_api_footstep_filter_keeps_one_row_per_step_as_the_page_says():
    text = (ROOT / "docs" / "api.md").read_text(encoding="utf-8")
    start = text.index("**Markers come once per player that crosses them**")
    snippet = re.search(r"^```python\n(.*?)^```", text[start:], re.S | re.M).group(1)
    claim = re.search(r"keeps (\d+), (\d+), (\d+) and (\d+) of the (\d+), (\d+), (\d+)\s+and (\d+)", text[start:])
    kept_claim, raw_claim = [int(v) for v in claim.groups()[:4]], [int(v) for v in claim.groups()[4:]]
    graph = graphrt.load(ROOT / "graphs" / "character.yaml")
    crowd = graph.instantiate(4)
    crowd.set("speed", np.array([0.0, 1.4, 2.4, 3.5]))
    raw, kept = np.zeros(4, int), np.zeros(4, int)

    def play_footsteps(instance, time):
        np.add.at(kept, instance, 1)

    for _ in range(600):
        frame = crowd.update(1 / 60)
        np.add.at(raw, frame.events.of("left_foot_down").instance, 1)
        exec(snippet, {"np": np, "graph": graph, "crowd": crowd, "frame": frame, "play_footsteps": play_footsteps})
    assert raw.tolist() == raw_claim and kept.tolist() == kept_claim
    assert kept[0] == 0 and np.all(2 * kept[1:] == raw[1:])     # none standing, one per step
