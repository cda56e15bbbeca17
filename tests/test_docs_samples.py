"""The sample outputs of `graphrt inspect` in docs/poses-rigs-clips.md are what the
command prints today (review R6 B4: the samples had gone stale). Each `$ graphrt
inspect ../shared/data/…` line of the page is run and its output compared, line by
line, with the lines the page shows under it (stderr for a failing command)."""
from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest

from conftest import SHARED_DATA, shared_file
from graphrt.cli.main import main

PAGE = Path(__file__).resolve().parents[1] / "docs" / "poses-rigs-clips.md"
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
