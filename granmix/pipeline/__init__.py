"""The build steps from the campaigns to every shipped number (``granmix pipeline list|run|check``).

:mod:`granmix.pipeline.steps` declares the steps; :mod:`granmix.pipeline.build` holds the data
steps' builders, :mod:`granmix.pipeline.closure` the import closure that makes a step's code
inputs, :mod:`granmix.pipeline.compare` the comparisons ``check`` makes. The steps run in a source
checkout (they read ``campaigns/`` and write ``docs/`` and the README).

Imported on first use (PEP 562): a builder's import of this package does not bring in the steps'
declarations, and so does not make every reading a code input of every data step.
"""

from granmix._lazy import lazy_attributes

__all__ = ["STEPS", "Step", "check", "ordered", "run", "status"]

__getattr__ = lazy_attributes(__name__, {name: "steps" for name in __all__}, globals())
