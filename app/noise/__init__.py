"""GPU noise with float64 twins: the public face of the noise library.

* :func:`functions` - every registered function (:class:`NoiseInfo`: name, dim, out, the GLSL
  ``call`` over ``p``, parameters, hash back-ends, doc);
* :func:`sample` - values at points, float64 numpy: on the GPU (a shared headless context or
  yours) or from the float64 twin (``device="cpu"``);
* :func:`glsl` - self-contained GLSL of one function for your own shader (no ``#version``,
  ``#include`` or, with hash back-ends 2 and 3, uniform); :func:`permutation_texture` - the one
  texture hash back-end 1 reads; :func:`glsl_defines` - the defines that compile the library
  itself without uniforms, for :func:`noisefx.resolve` users.

Everything else in ``noisefx.noise.*`` (the registry, samplers, bindings, twins) is the
project's own machinery; see docs/noise.md.
"""

from noisefx.noise.api import NoiseInfo, functions, sample
from noisefx.noise.export import glsl, glsl_defines, permutation_texture

__all__ = ["NoiseInfo", "functions", "glsl", "glsl_defines", "permutation_texture", "sample"]
