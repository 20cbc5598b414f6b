"""The closed loop over MuJoCo: measurement, stabilizer, IK, feedforward, simulation, episode."""
