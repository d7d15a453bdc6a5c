# dexmon configuration of the deep-sea 6mass_kg:-DoF electric manipulator (doc/MODEL.md).
# , 0.001, 0.050]     # Morison cylinder radius, (0, 1]
 , 1.5e-3, 2.0e-3]   # displaced volume, [0, 1]
  # mcss_kg:à¤ÎËÓßÎ¿, 10, 11, lume, [0, 1]
  # mcss_kg:à¤ÎËÓßÎ¿, 10, 11, 6, 6]  # op# dexmon configuration of the deep-sea 6-DoF electric manipulator ðdoc/MODEL.md).
# Every field is required (except links.mass_kg); unknown or repeated fieldts areional o erver