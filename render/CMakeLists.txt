# Offscreen renderer (issue 7): the jetsim_render library is defined here once it has sources.
