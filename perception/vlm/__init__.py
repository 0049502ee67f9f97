"""Vision-language backends behind :class:`tracer_bt.protocols.VLM` (``--vlm NAME``)."""
