"""The viewer shows a code-agent node's programs and outputs: the golden code-agent trace exported to a real
.rrd and read back, its summary text at the node's index on the node timeline."""

from __future__ import annotations

from pathlib import Path

from alpha_trace.events import CodeExecuted
from recorder import TraceReader
from tests.viz.panels import indexes, text
from tests.viz.rrd import rows
from viz import NODE_SUMMARY, export_rrd

GOLDEN = Path(__file__).resolve().parents[2] / "sample_runs" / "files-rename-code-agent.mcap"


def test_the_code_agent_nodes_summary_shows_each_program_its_exit_status_and_output(tmp_path: Path) -> None:
    out = tmp_path / "code.rrd"
    export_rrd(GOLDEN, out)
    reader = TraceReader(GOLDEN)
    steps = [e for e in reader.events() if isinstance(e, CodeExecuted)]
    node = steps[0].node
    shown = text(rows(str(out)), NODE_SUMMARY, indexes(reader)[node])
    assert "## Code agent:" in shown and "stopped: it said done" in shown
    for step in (s for s in steps if s.node == node and s.program):
        assert step.program.splitlines()[0] in shown and f"exit status **{step.exit_status}**" in shown
    assert "renamed ~/Documents/report-draft.txt to report-final.txt" in shown
