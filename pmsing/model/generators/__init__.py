"""Robot generators that studies may call by name (trusted code inside pmsing; never a user's file)."""

GENERATORS = ("stewart",)
