within BrakeSqueal.Sources;
model SpeedProfile "Omega(t) linear between (time, speed) points, constant outside; exact angle (python SpeedProfile)"
  extends BrakeSqueal.Interfaces.PartialDrive;
  parameter BrakeSqueal.Units.SI.Time times[:] = {0, 1} "Times of the points, from 0, increasing strictly";
  parameter BrakeSqueal.Units.NonSI.AngularVelocity_rpm speeds_rpm[:] = {4, 4} "Speeds at the points";
protected
  final parameter Integer np = size(times, 1) "Number of points";
  final parameter BrakeSqueal.Units.SI.AngularVelocity w[np] = BrakeSqueal.Functions.resize(speeds_rpm, np)*0.10471975511965977 "Speeds [rad/s]";
  Integer k "Current segment";
equation
  assert(np >= 2 and size(speeds_rpm, 1) == np, "drive.profile = " + String(np)
    + " is invalid: needs at least two [time, speed_rpm] points");
  for i in 2:np loop
    assert(times[1] == 0 and times[i] > times[i - 1], "drive.profile = " + String(times[i])
      + " is invalid: times must start at 0 and increase strictly");
  end for;
  k = min(max(sum({if noEvent(time >= times[i]) then 1 else 0 for i in 1:np}), 1), np - 1);
  speed = if start_from_rest and initial() then 0.0 else noEvent(if time >= times[np] then w[np]
    else w[k] + (w[k + 1] - w[k])*(time - times[k])/(times[k + 1] - times[k]));
  acceleration = noEvent(if time >= times[np] then 0.0 else (w[k + 1] - w[k])/(times[k + 1] - times[k]));
  angle = noEvent(if time >= times[np] then sum({0.5*(w[i] + w[i + 1])*(times[i + 1] - times[i]) for i in 1:np - 1}) + w[np]*(time - times[np])
    else sum({if i < k then 0.5*(w[i] + w[i + 1])*(times[i + 1] - times[i]) else 0.0 for i in 1:np - 1})
    + w[k]*(time - times[k]) + 0.5*(w[k + 1] - w[k])/(times[k + 1] - times[k])*(time - times[k])^2);
end SpeedProfile;
