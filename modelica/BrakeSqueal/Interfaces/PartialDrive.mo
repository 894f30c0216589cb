within BrakeSqueal.Interfaces;
partial model PartialDrive "Prescribed disc rotation: speed, angular acceleration and rotation angle"
  parameter Boolean start_from_rest = false "true: the disc is at rest during initialisation (static equilibrium, Sec. 5.4.1) and at speed from t = 0";
  BrakeSqueal.Interfaces.RealOutput speed(unit = "rad/s") "Disc speed Omega (anticlockwise > 0)";
  BrakeSqueal.Interfaces.RealOutput acceleration(unit = "rad/s2") "Angular acceleration dOmega/dt";
  BrakeSqueal.Interfaces.RealOutput angle(unit = "rad") "Rotation angle since t = 0";
end PartialDrive;
