# The Stewart platform carrying 0-5 kg at its task frame, with masses ±10 %.
mass_scale: [0.9, 1.1]
payload:
  mass: [0.0, 5.0]
