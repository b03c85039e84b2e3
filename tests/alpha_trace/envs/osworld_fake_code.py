"""The fake OSWorld VM's code-agent endpoints: /run_bash_script for a few commands (cat, echo TEXT > FILE,
seq N; a loop or sleep never ends, so it times out) and /run_python (print() and range() only)."""

from __future__ import annotations

from typing import Any, Protocol

__all__ = ["run_bash_script", "run_python_snippet"]


class _Files(Protocol):
    def files(self) -> dict[str, str]: ...
    def write_file(self, path: str, text: str) -> bool: ...


def _answer(output: str, error: str = "", returncode: int = 0) -> dict[str, Any]:
    """The VM server's reply to a program: success exactly when it exited 0."""
    return {"status": "success" if returncode == 0 else "error", "output": output, "error": error,
            "returncode": returncode}


def run_bash_script(desktop: _Files, script: str, timeout: int) -> dict[str, Any]:
    out: list[str] = []
    for line in [ln.strip() for ln in script.splitlines() if ln.strip()]:
        words = line.split()
        if line.startswith("while ") or words[0] == "sleep":
            return _answer("\n".join(out), f"Script execution timed out after {timeout} seconds", -1)
        if words[0] == "cat" and len(words) == 2 and words[1] in desktop.files():
            out.append(desktop.files()[words[1]].rstrip("\n"))
        elif words[0] == "echo" and ">" in words and desktop.write_file(words[-1], " ".join(words[1:-2])):
            continue
        elif words[0] == "seq" and len(words) == 2:
            out.extend(str(i) for i in range(1, int(words[1]) + 1))
        else:
            return _answer("\n".join(out), f"bash: {line}: failed", 1)
    return _answer("\n".join(out) + ("\n" if out else ""))


def run_python_snippet(code: str) -> dict[str, Any]:
    printed: list[str] = []
    try:
        exec(code, {"__builtins__": {"print": lambda *a: printed.append(" ".join(map(str, a))), "range": range}})
    except Exception as exc:  # what `python -c` prints on the VM
        return _answer("\n".join(printed), f"{type(exc).__name__}: {exc}", 1)
    return _answer("\n".join(printed))
