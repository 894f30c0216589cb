within BrakeSqueal.Examples.Fig5_5Tuned;
model RigDrive "Rig drive of scenario fig5_5_tuned"
  extends BrakeSqueal.Sources.ConstantSpeed(speed_rpm = 4.0);
end RigDrive;
