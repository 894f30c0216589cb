within BrakeSqueal.Sources;
model ConstantSpeed "Omega = speed_rpm 2 pi / 60 for t >= 0 (python ConstantSpeed)"
  extends BrakeSqueal.Interfaces.PartialDrive;
  parameter BrakeSqueal.Units.NonSI.AngularVelocity_rpm speed_rpm = 4.0 "Disc speed (thesis Fig. 5.5: 4 rev/min)";
equation
  assert(speed_rpm > 0, "drive.speed_rpm = " + String(speed_rpm) + " is invalid: must be > 0 rev/min");
  speed = if start_from_rest and initial() then 0.0 else speed_rpm*0.10471975511965977;
  acceleration = 0.0;
  angle = speed_rpm*0.10471975511965977*time;
end ConstantSpeed;
