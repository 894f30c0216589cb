within BrakeSqueal.Examples;
model FreePin "Free pin of the default scenario (no contact, no load): each mode rings at its damped frequency"
  parameter BrakeSqueal.Records.PinOnDiscData data = BrakeSqueal.Examples.Fig5_5Tuned.Data() "Scenario data (pin modes)";
  parameter Integer nodes = 13 "Number of contact points of the data (a number: connector array size)";
  BrakeSqueal.Components.ModalPin pin(nPoints = nodes, omega = data.pin_omega, zeta = data.pin_zeta,
    shape_x = data.pin_shape_x, shape_y = data.pin_shape_y, load_shape = data.pin_load_shape) "Pin, free";
initial equation
  pin.q = zeros(pin.nModes);
  pin.dq = ones(pin.nModes);
  annotation (experiment(StartTime = 0, StopTime = 0.005, Interval = 1e-06, Tolerance = 1e-10));
end FreePin;
