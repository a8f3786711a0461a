// Dense convex QP solver; see include/jetsim/qp/.
