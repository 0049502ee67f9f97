"""Vision-language backends behind :class:`tracer_bt.protocols.VLM` (``--vlm NAME``).

Backends are imported by name through ``tracer_bt.providers.VLMS`` and the entry-point group
``tracer_bt.vlms``, so choosing one never imports the others:

- ``oracle`` (oracle.py): the simulator's own state;
- ``vision`` (vision.py): the offline default, from the RGB-D frame (vision_features.py,
  vision_model.py; data and training: scenes.py, folds.py, vision_data.py, vision_train.py);
- ``openai`` (openai.py): an OpenAI-compatible server (openai_config.py, prompts.py,
  answers.py).

``tracer-bt eval-cot`` (eval_cli.py, cot_eval.py) scores them. This package face exports
nothing itself (docs/vlm.md).
"""

__all__: list[str] = []
