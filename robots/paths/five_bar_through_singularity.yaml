# Five-bar (robots/five_bar.urdf, robots/five_bar.xml): straight down the line x = 0.1 m from the home
# pose (0.1, 0.30) to (0.1, 0.09), through the Type-II singular pose (0.1, 0.15) at s = 5/7, where
# the two distal links are collinear.
type: expressions
pieces:
  - s: [0, 1]
    x: ["0.1", "0.30 - 0.21*s"]
