// The plant: Bullet world, turbine models, sensors and fault injection; see include/jetsim/sim/.
