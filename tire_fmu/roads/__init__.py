"""Roads: the surfaces the contact samples, a layer of their own below the physics.

Data flows one way: road -> contact -> rigid ring -> integrator -> model.  A road answers heights (and, for
roads that vary across, cross slopes) at road / world coordinates; it knows nothing of the tire.

- :mod:`.profiles`: base surfaces (flat, drum), obstacle profiles along the road (cleats, steps, potholes,
  CSV traces, random roads), the CSV grid z(x, y), and :func:`~.profiles.profile_from_spec`, the factory of
  the FMU's ``road_profile`` strings.
"""
