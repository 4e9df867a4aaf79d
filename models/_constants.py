"""Physical constants shared by the models (a leaf module: it imports nothing from ``models``)."""

GRAVITY = 9.81  # m/s^2
