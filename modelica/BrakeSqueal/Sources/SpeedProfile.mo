within BrakeSqueal.Sources;
model SpeedProfile "Omega(t) linear between (time, speed) points, constant outside; exact angle (python SpeedProfile)"
  extends BrakeSqueal.Interfaces.PartialDrive;
  parameter BrakeSqueal.Units.SI.Time times[:] = {0, 1} "Times of the points, from 0, increasing strictly";
  parameter BrakeSqueal.Units.NonSI.AngularVelocity_rpm speeds_rpm[:] = {4, 4} "Speeds at the points";
protected
  final parameter Integer np = size(times, 1) "Number of points";
  final parameter BrakeSqueal.Units.SI.AngularVelocity w[np] = BrakeSqueal.Functions.resize(speeds_rpm, np)*0.10471975511965977 "Speeds [rad/s]";
equation
  assert(np >= 2 and size(speeds_rpm, 1) == np, "drive.profile = " + String(np)
    + " is invalid: needs at least two [time, speed_rpm] points");
  for i in 2:np loop
    assert(times[1] == 0 and times[i] > times[i - 1], "drive.profile = " + String(times[i])
      + " is invalid: times must start at 0 and increase strictly");
  end for;
  speed = if start_from_rest and initial() then 0.0 else BrakeSqueal.Functions.speedProfile(times, w, time, 1);
  acceleration = BrakeSqueal.Functions.speedProfile(times, w, time, 2);
  angle = BrakeSqueal.Functions.speedProfile(times, w, time, 3);
end SpeedProfile;
