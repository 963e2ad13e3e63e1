"""CAREN, the simulated robot: URDF, Pinocchio kinematics, Exudyn multibody simulation, camera, scenes."""
