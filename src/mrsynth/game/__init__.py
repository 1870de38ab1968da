"""The GR(1) game: finite-domain variables and the six parts of a specification (:mod:`.game`),
and its bit-level form with the layout of each variable's bits (:mod:`.bits`)."""
