"""Roads: the surfaces the contact samples, a layer of their own below the physics.

Data flows one way: road -> contact -> rigid ring -> integrator -> model.  A road answers heights (and, for
roads that vary across, cross slopes) at road / world coordinates; it knows nothing of the tire.

- :mod:`.profiles`: base surfaces (flat, drum), obstacle profiles along the road (cleats, steps, potholes,
  CSV traces, random roads), the CSV grid z(x, y), and :func:`~.profiles.profile_from_spec`, the factory of
  the FMU's ``road_profile`` strings.
- :mod:`.crg`: ASAM OpenCRG 1.2 roads (``.crg`` files, ASCII and binary), evaluated as the ASAM reference C API
  does, and the world road ``road_profile = "crg:PATH"`` (the road type ``crg`` it registers).
"""

from . import crg, profiles  # noqa: F401  (crg registers the road type "crg" of profiles.profile_from_spec)
