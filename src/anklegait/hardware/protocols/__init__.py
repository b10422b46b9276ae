"""Byte-level protocols: pure functions and streaming parsers, bytes in and typed values out.

Parsers never raise on bad bytes; they count checksum errors, resyncs and dropped bytes in a
:class:`~anklegait.hardware.protocols.stats.ParserStats`.
"""

from anklegait.hardware.protocols.stats import ParserStats

__all__ = ["ParserStats"]
