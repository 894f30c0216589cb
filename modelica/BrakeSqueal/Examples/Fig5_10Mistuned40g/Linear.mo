within BrakeSqueal.Examples.Fig5_10Mistuned40g;
model Linear "Linear model of scenario fig5_10_mistuned_40g: eq. (4.18) with mu = mu(V = 1) = 0.150132 and the disc's rotation terms, impulse response"
  extends BrakeSqueal.Examples.BaseClasses.PinOnDiscRig(
    data = BrakeSqueal.Examples.Fig5_10Mistuned40g.Data(),
    nodes = 13,
    initial_state = BrakeSqueal.Types.InitialState.given,
    pin_dq_start = impulse*pin_tangential_row,
    load(static_load = 0),
    contact(unilateral = false),
    redeclare model FrictionLaw = BrakeSqueal.Examples.Fig5_10Mistuned40g.LinearFriction,
    redeclare model Drive = BrakeSqueal.Examples.Fig5_10Mistuned40g.RigDrive);
  parameter BrakeSqueal.Units.SI.Impulse impulse = 0.001 "Force impulse on the pin tip in the sliding direction (contact centre) at t = 0";
  annotation (experiment(StartTime = 0, StopTime = 0.01, Interval = 1e-05, Tolerance = 1e-08));
end Linear;
