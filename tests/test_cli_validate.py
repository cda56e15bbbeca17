"""`graphrt validate` on the command line: exit codes, text/json/github output on the
invalid corpus and on valid folders, usage errors, --list-codes, --strict."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from graphrt.cli.main import main
from graphrt.compile.codes import all_codes

from test_validate import ASSETS, CORPUS, LIMITS, VALID, corpus_files, expectations

PROJECT = Path(__file__).resolve().parent.parent

# Every corpus file trips with the default limits, except the two whose real content
# would be megabytes (a file over 4 MiB; 500,000 values): their `# limits:` line lowers
# the limit, which the CLI gets as `--limit NAME=N`.
CLI_CORPUS = corpus_files()
LOWERED = {"too_large.yaml", "too_many_values.yaml"}


def limit_args(path: Path) -> list[str]:
    """`--limit NAME=N` for a corpus file's `# limits:` line (none for most files)."""
    if not path.exists():
        return []
    found = LIMITS.search(path.read_bytes().decode("utf-8", "replace"))
    return ["--limit", f"{found.group(1)}={found.group(2)}"] if found else []


def test_only_the_megabyte_cases_lower_the_limits():
    assert {p.name for p in corpus_files() if limit_args(p)} == LOWERED


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(["validate", *argv])
    out, err = capsys.readouterr()
    return code, out, err


@pytest.mark.parametrize("fmt", ["text", "json", "github"])
@pytest.mark.parametrize("path", CLI_CORPUS, ids=lambda p: p.name)
def test_each_invalid_file_exits_1_with_its_code(capsys, path: Path, fmt: str):
    expected, _ = expectations(path)
    only_warnings = all(all_codes()[c].severity.value == "warning" for c, _l, _c in expected)
    args = [str(path), "--root", str(ASSETS), "--format", fmt] + (["--strict"] if only_warnings else [])
    args += limit_args(path)
    code, out, err = run_cli(capsys, *args)
    assert code == 1, out + err
    assert "Traceback" not in out + err
    if fmt == "json":
        report = json.loads(out)
        assert report["version"] == 1 and report["summary"]["invalid"] == 1
        (entry,) = report["files"]
        assert entry["file"] == str(path) and entry["valid"] is False
        got = {(d["code"], d["line"], d["column"]) for d in entry["diagnostics"]}
        assert got == set(expected)
    elif fmt == "github":
        for code_, line, col in expected:
            kind = all_codes()[code_].severity.value
            where = f"line={line},col={col}," if line else ""
            assert f"::{kind} file={path},{where}title={code_}::" in out, out
    else:
        for code_, line, col in expected:
            where = f"{path}:{line}:{col}: " if line else f"{path}"
            assert where in out and f"[{code_}]: " in out, out
        assert out.rstrip().splitlines()[-1].startswith("1 file checked: 0 valid, 1 invalid")


def test_valid_folders_exit_0(capsys):
    code, out, _ = run_cli(capsys, str(VALID))
    assert code == 0 and out.strip() == "3 files checked: 3 valid, 0 invalid (0 errors, 0 warnings)"
    code, out, _ = run_cli(capsys, str(PROJECT / "graphs"), "--format", "json")
    report = json.loads(out)
    assert code == 0 and report["summary"]["invalid"] == 0 and report["summary"]["files"] >= 1


def test_warnings_pass_unless_strict(capsys):
    path = str(CORPUS / "unused_node.yaml")
    code, out, _ = run_cli(capsys, path, "--root", str(ASSETS))
    assert code == 0 and "warning[unused-node]" in out
    code, out, _ = run_cli(capsys, path, "--root", str(ASSETS), "--strict", "--format", "json")
    report = json.loads(out)
    assert code == 1 and report["strict"] is True and report["files"][0]["valid"] is False


def test_folders_and_globs_are_expanded(capsys, tmp_path: Path):
    code, out, _ = run_cli(capsys, str(CORPUS), "--root", str(ASSETS), "--format", "json")
    report = json.loads(out)
    assert code == 1 and report["summary"]["files"] == len(corpus_files())
    code, out, _ = run_cli(capsys, str(VALID / "*.yaml"), "--format", "json")
    assert code == 0 and sorted(Path(f["file"]).name for f in json.loads(out)["files"]) == ["blend.yaml", "machine.yaml"]


@pytest.mark.parametrize("argv", [
    [],                                        # no PATH
    ["does/not/exist.yaml"],                   # a PATH that does not exist
    ["nothing-matches-*.yaml"],                # a glob that matches nothing
    ["--frobnicate", "x.yaml"],                # an unknown option
    [str(VALID), "--root", "no/such/dir"],     # a --root that does not exist
    [str(VALID), "--format", "xml"],           # an unknown format
    [str(VALID), "--limit", "max_byte=10"],    # an unknown limit
    [str(VALID), "--limit", "max_bytes=ten"],  # not a number
    [str(VALID), "--limit", "max_bytes=0"],    # not a limit
    [str(VALID), "--limit", "max_bytes"],      # no value
])
def test_usage_errors_exit_2(capsys, argv):
    with pytest.raises(SystemExit) as info:
        raise SystemExit(main(["validate", *argv]))
    assert info.value.code == 2
    assert "Traceback" not in capsys.readouterr().err


def test_an_oversized_document_exits_1(capsys, tmp_path: Path):
    big = tmp_path / "big.yaml"
    big.write_text("graphrt: 1\n" + "# padding\n" * 600_000)     # about 6 MB
    code, out, _ = run_cli(capsys, str(big))
    assert code == 1 and "error[too-large]" in out


def test_a_lowered_limit_applies_to_every_file_and_worker(capsys):
    files = [str(VALID / "blend.yaml"), str(VALID / "machine.yaml")]
    assert run_cli(capsys, *files)[0] == 0
    for jobs in ("1", "2"):
        code, out, _ = run_cli(capsys, *files, "--limit", "max_bytes=200", "--jobs", jobs)
        assert code == 1 and out.count("error[too-large]") == 2, out
    code, out, _ = run_cli(capsys, *files, "--limit", "max_string=5", "--limit", "max_bytes=100_000")
    assert code == 1 and out.count("error[too-long-string]") == 2, out


def test_list_codes_prints_the_catalogue(capsys):
    code, out, _ = run_cli(capsys, "--list-codes")
    lines = out.strip().splitlines()
    assert code == 0 and [line.split()[0] for line in lines] == sorted(all_codes())
    code, out, _ = run_cli(capsys, "--list-codes", "--format", "json")
    codes = json.loads(out)["codes"]
    assert {c["code"] for c in codes} == set(all_codes())
    assert all(c["severity"] in ("error", "warning") and c["summary"] for c in codes)


def test_github_annotations_escape_their_fields():
    from graphrt.cli.cmd_validate import github_line
    from graphrt.diagnostics import Diagnostic, Severity
    line = github_line(Diagnostic("unknown-node", "50% of a\nloop", Severity.WARNING, "a,b:c.yaml", 3, 7,
                                  ("nodes", "x", "a"), "did you mean 'y'?"))
    assert line == ("::warning file=a%2Cb%3Ac.yaml,line=3,col=7,title=unknown-node::"
                    "50%25 of a%0Aloop (did you mean 'y'?) [at nodes.x.a]")


def test_the_installed_command_in_a_subprocess():
    env = dict(os.environ, PYTHONPATH=str(PROJECT))
    proc = subprocess.run([sys.executable, "-m", "graphrt.cli.main", "validate", str(CORPUS), "--root", str(ASSETS),
                           "--format", "github"], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 1, proc.stderr
    assert "::error file=" in proc.stdout and "title=unknown-state::" in proc.stdout
    assert "Traceback" not in proc.stderr
    proc = subprocess.run([sys.executable, "-m", "graphrt.cli.main", "validate", str(VALID)],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0 and "3 valid" in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "graphrt.cli.main", "validate", "missing.yaml"],
                          capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 2 and "no such file or folder" in proc.stderr


def test_worker_processes_give_the_same_report(capsys):
    args = [str(CORPUS), "--root", str(ASSETS), "--format", "json"]
    serial = run_cli(capsys, *args, "--jobs", "1")
    parallel = run_cli(capsys, *args, "--jobs", "2")
    assert serial[0] == parallel[0] == 1
    assert json.loads(serial[1]) == json.loads(parallel[1])
