"""Game traces in the JSONL format of the reference traces (docs/trace-format.md): the recorder
(:mod:`microrts_env.trace.recorder`), its CLI ``python -m microrts_env.trace`` (:mod:`microrts_env.trace.cli`) and
the interactive replay page (:mod:`microrts_env.trace.page`)."""

from .cli import main
from .recorder import TraceWriter, record, trace_header, write_trace

__all__ = ["TraceWriter", "main", "record", "trace_header", "write_trace"]
