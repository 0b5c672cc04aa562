# The leg pair carrying 0-0.5 kg at its task point (the end of the two legs), the model otherwise
# exact: the set `pmsing limits --payload` raises to the largest payload the path stays trackable with.
payload:
  mass: [0.0, 0.5]
