# Simulator core and mbc-sim.
