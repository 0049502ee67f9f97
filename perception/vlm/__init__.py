"""Vision-language backends behind :class:`tracer_bt.protocols.VLM` (``--vlm NAME``).

Backends are imported by name through ``tracer_bt.providers.VLMS`` (``oracle`` ->
``tracer_bt.perception.vlm.oracle:OracleVLM``), so this package face exports nothing itself.
"""

__all__: list[str] = []
