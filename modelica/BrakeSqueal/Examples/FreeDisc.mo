within BrakeSqueal.Examples;
model FreeDisc "Free rotating disc of the default scenario: each mode pair rings at omega +- n Omega (eqs. 2.5-2.8)"
  import SI = BrakeSqueal.Units.SI;
  parameter BrakeSqueal.Records.PinOnDiscData data = BrakeSqueal.Examples.Fig5_5Tuned.Data() "Scenario data (disc modes)";
  parameter Integer nodes = 13 "Number of contact points of the data (a number: connector array size)";
  parameter BrakeSqueal.Units.NonSI.AngularVelocity_rpm speed_rpm = 600 "Disc speed (fast, so that the splitting 2 n Omega shows)";
  BrakeSqueal.Sources.ConstantSpeed drive(speed_rpm = speed_rpm) "Drive";
  BrakeSqueal.Components.ModalDisc disc(nPoints = nodes, omega = data.disc_omega, zeta = data.disc_zeta,
    nodal_diameters = data.disc_nodal_diameters, nodal_circles = data.disc_nodal_circles, kind = data.disc_kind,
    normal_profile = data.disc_normal_profile, tangential_profile = data.disc_tangential_profile,
    mistuning_mass = data.mistuning_mass, mistuning_angle = data.mistuning_angle,
    mistuning_profile = data.disc_mistuning_profile) "Disc, contact points free";
initial equation
  disc.q = zeros(disc.nModes);
  disc.dq = ones(disc.nModes);
equation
  connect(drive.speed, disc.speed);
  connect(drive.acceleration, disc.acceleration);
  connect(drive.angle, disc.angle);
  annotation (experiment(StartTime = 0, StopTime = 0.005, Interval = 1e-06, Tolerance = 1e-10));
end FreeDisc;
