"""The recorder: MCAP traces written from the event stream and read back as events, images and DataFrames."""

from recorder.code_table import CODE_COLUMNS, code_frame
from recorder.commands import (TABLE_FORMATS, TABLES, format_info, info_dict, recover_file, table_frame,
                               write_table)
from recorder.errors import (CorruptChunkError, CorruptImageError, CorruptTraceError, ImageDigestError,
                             NoReadableTracesError, NotATraceError, NotMcapError, RecorderClosedError, TraceError,
                             TraceNotFoundError, TraceWarning, TruncatedTraceError, TruncatedTraceWarning,
                             UnknownScreenshotError, UnsupportedSchemaError)
from recorder.foxglove import export_foxglove
from recorder.importers import (ImportedTrace, NotAResultsTreeError, OSWorldImportError, ResultsNotFoundError, TaskRun,
                                action_text, find_task_dirs, import_osworld, import_task, read_task, task_events,
                                trace_path)
from recorder.frames import (CALL_COLUMNS, ITERATION_COLUMNS, NODE_COLUMNS, ROOT, SELECTION_COLUMNS, calls_frame,
                             image_refs, iterations_frame, node_table, nodes_frame, selections_frame)
from recorder.reader import RawRecord, TraceInfo, TraceReader
from recorder.recording import record
from recorder.recovery import RecoveryReport, recover
from recorder.redaction import MIN_SECRET_LENGTH, REDACTED, SECRET_SUFFIXES, Redactor
from recorder.schemas import compressed_image_schema, event_schema, event_schema_bytes, schema_name
from recorder.stored import StoredImage
from recorder.stats import (MEAN_COLUMNS, RUN_COLUMNS, STATS_COLUMNS, Unreadable, runs_frame, stats_dict, stats_frame,
                            trace_paths)
from recorder.well_known import (FOXGLOVE_IMAGE_SCHEMA, FOXGLOVE_IMAGE_TOPIC, MESSAGE_ENCODING, PNG, PROFILE,
                                 RUN_METADATA, TABLE_PREFIX, SCHEMA_ENCODING, SCHEMA_PREFIX, SCHEMA_VERSION,
                                 SUPPORTED_SCHEMA_VERSIONS, TOPIC_PREFIX, header_profile, kind_of_topic,
                                 profile_version, topic_of)
from recorder.writer import McapRecorder, encode_event, run_metadata

# What a user imports. The other names imported above serve the command line and the other packages
# (alpha_trace.cli, replay, viz); they are not the public surface and may change.
__all__ = [
    # writing: your own agent's run (record), or any event stream (McapRecorder)
    "record", "McapRecorder", "Redactor",
    # reading
    "TraceReader", "TraceInfo", "recover", "RecoveryReport", "export_foxglove", "import_osworld", "ImportedTrace",
    # DataFrames
    "nodes_frame", "calls_frame", "iterations_frame", "selections_frame", "runs_frame", "stats_frame",
    # format
    "SCHEMA_VERSION",
    # errors and warnings
    "TraceError", "TraceNotFoundError", "NotATraceError", "NotMcapError", "UnsupportedSchemaError",
    "TruncatedTraceError", "CorruptTraceError", "TraceWarning", "TruncatedTraceWarning", "OSWorldImportError",
]
