// Plain value types crossing modules; see the headers in include/jetsim/signals/.
