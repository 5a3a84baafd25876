"""granmix: calibrate and validate a two-phase model of dry and saturated granular flows.

Parts (each depends only on those before it): ``model`` <- ``data`` <-
``fitting`` / ``validation`` <- ``reports`` <- ``cli``.
"""

from . import presets
from .model import Material, steady_shear, steady_shear_star

__version__ = "0.1.0"
__all__ = ["presets", "Material", "steady_shear", "steady_shear_star", "__version__"]
