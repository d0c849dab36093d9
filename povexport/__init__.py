"""povexport: a pyrt scene (``pyrt.SceneDescription``) as a POV-Ray 3.7 ``.pov`` file.

A faithful translation in POV-Ray's own terms: every primitive by its SDL name, transforms as
``matrix < … >`` in POV-Ray's row-vector layout, the camera keywords as written (POV-Ray
evaluates them as pyrt does), point lights, pigments and finishes, ``background``, and
``#version 3.7;`` with ``global_settings { assumed_gamma 1.0 … }``. The same scene gives a
byte-identical file; numbers are written in their shortest round-trip form.

The exporter is the guard against hostile input (POV-Ray 3.7's file-I/O restrictions do not
work in the Debian build): it writes no directive but ``#version``, never file I/O, only
finite numbers, and a user's object name only as a comment after checking it.

    import povexport
    text = povexport.to_pov(pyrt.load_scene("examples/showcase.toml"), 640, 480)
"""

from .passes import AOV_PASSES, decode_distance, decode_ids, decode_normals
from .sdl import ExportError, safe_comment, sdl_number, sdl_vector
from .writer import export, to_pov

__all__ = ["AOV_PASSES", "ExportError", "decode_distance", "decode_ids", "decode_normals",
           "export", "safe_comment", "sdl_number", "sdl_vector", "to_pov"]
