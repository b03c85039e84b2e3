"""OSWorld's code surface: programs run on the VM through DesktopEnv's controller (its ``/run_python``
and ``/run_bash_script`` endpoints), never on this machine. Chrome tasks get none, as the paper says."""

from __future__ import annotations

from typing import Any

from alpha_trace.code.programs import MAX_OUTPUT_CHARS, MAX_PROGRAM_CHARS, CodeSurface, cut

__all__ = ["SURFACE", "TIMEOUT_S", "surface_for", "run_on_vm"]

TIMEOUT_S = 30  # the controller's bash timeout; a program still running then is cut and says so
BROWSER_DOMAINS = frozenset({"chrome"})

SURFACE = CodeSurface(
    name="osworld-controller", languages=("bash", "python"),
    summary="bash or Python programs run on the virtual machine through its controller",
    manual=("A program runs on the virtual machine (Ubuntu, user 'user', home /home/user) as a bash script "
            f"(```bash, stopped after {TIMEOUT_S} s) or a Python script (```python). Settings of most applications "
            "live in files under ~/.config; edit them with care and check the result by reading it back. "
            f"At most {MAX_PROGRAM_CHARS} characters run; each output keeps its first {MAX_OUTPUT_CHARS} characters."))


def surface_for(domain: str) -> CodeSurface | None:
    return None if domain in BROWSER_DOMAINS else SURFACE


def run_on_vm(controller: Any, program: str, language: str) -> tuple[str, str, int, str, bool, bool]:
    """Run one program through DesktopEnv's PythonController: (stdout, stderr, exit status, limit, cut
    flags). A controller that gives no answer counts as a failed program (exit status -1)."""
    if len(program) > MAX_PROGRAM_CHARS:
        return "", f"the program has {len(program)} characters; at most {MAX_PROGRAM_CHARS} run", 2, "size", False, False
    if language == "python":
        answer = controller.run_python_script(program)
    else:
        answer = controller.run_bash_script(program, timeout=TIMEOUT_S)
    answer = answer if isinstance(answer, dict) else {"status": "error", "error": "the VM's controller gave no answer"}
    stdout, out_cut = cut(str(answer.get("output") or ""))
    stderr, err_cut = cut(str(answer.get("error") or answer.get("message") or ""))
    code = answer.get("returncode")
    status = int(code) if isinstance(code, int) else (0 if answer.get("status") == "success" else 1)
    limit = "time" if "timed out" in stderr.lower() else ""
    return stdout, stderr, status, limit, out_cut, err_cut
