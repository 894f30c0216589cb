within BrakeSqueal.Examples.Fig5_10Mistuned40g;
model RigDrive "Rig drive of scenario fig5_10_mistuned_40g"
  extends BrakeSqueal.Sources.ConstantSpeed(speed_rpm = 4.0);
end RigDrive;
