within BrakeSqueal;
package Units "Unit types, named as in Modelica.Units (the library is self-contained)"
  package SI "SI types used by the library (names and units as in Modelica.Units.SI)"
    type Time = Real(final quantity = "Time", final unit = "s") "Time";
    type Length = Real(final quantity = "Length", final unit = "m") "Length";
    type Position = Length "Position";
    type Distance = Length(min = 0) "Distance";
    type Radius = Length(min = 0) "Radius";
    type Velocity = Real(final quantity = "Velocity", final unit = "m/s") "Velocity";
    type Acceleration = Real(final quantity = "Acceleration", final unit = "m/s2") "Acceleration";
    type Mass = Real(final quantity = "Mass", final unit = "kg", min = 0) "Mass";
    type Force = Real(final quantity = "Force", final unit = "N") "Force";
    type Impulse = Real(final quantity = "Impulse", final unit = "N.s") "Impulse";
    type Angle = Real(final quantity = "Angle", final unit = "rad", displayUnit = "deg") "Angle";
    type AngularVelocity = Real(final quantity = "AngularVelocity", final unit = "rad/s") "Angular velocity";
    type AngularAcceleration = Real(final quantity = "AngularAcceleration", final unit = "rad/s2") "Angular acceleration";
    type AngularFrequency = Real(final quantity = "AngularFrequency", final unit = "rad/s") "Angular frequency";
    type Frequency = Real(final quantity = "Frequency", final unit = "Hz") "Frequency";
    type TranslationalSpringConstant = Real(final quantity = "TranslationalSpringConstant", final unit = "N/m") "Translational spring constant";
    type TranslationalDampingConstant = Real(final quantity = "TranslationalDampingConstant", final unit = "N.s/m") "Translational damping constant";
    type DampingCoefficient = Real(final quantity = "DampingCoefficient", final unit = "s-1") "Modal damping coefficient";
    type PerUnit = Real(unit = "1") "Dimensionless quantity";
  end SI;

  package NonSI "Non-SI types used for scenario parameters (names as in Modelica.Units.NonSI)"
    type Angle_deg = Real(final quantity = "Angle", final unit = "deg") "Angle in degree";
    type AngularVelocity_rpm = Real(final quantity = "AngularVelocity", final unit = "rev/min") "Angular velocity in revolutions per minute";
  end NonSI;

  type StiffnessPerLength = Real(final quantity = "StiffnessPerLength", final unit = "N/m2") "Contact stiffness per unit length of the contact line";
  type DampingPerLength = Real(final quantity = "DampingPerLength", final unit = "N.s/m2") "Contact damping per unit length of the contact line";
  // Mass-normalised modes carry half-integer powers of kg, which the Modelica unit grammar
  // (integer exponents only) cannot express: these types carry the quantity, and the unit
  // in their description; their unit attribute stays empty (unknown), so unit checking
  // does not reach through the modal coordinates.
  type ModalDisplacement = Real(final quantity = "ModalDisplacement") "Modal coordinate of mass-normalised modes [m kg^(1/2)]";
  type ModalVelocity = Real(final quantity = "ModalVelocity") "Modal velocity of mass-normalised modes [m kg^(1/2)/s]";
  type ModalAcceleration = Real(final quantity = "ModalAcceleration") "Modal acceleration of mass-normalised modes [m kg^(1/2)/s2]";
  type ModalForce = Real(final quantity = "ModalForce") "Generalised force on a mass-normalised mode [N kg^(-1/2)]";
  type ModeShape = Real(final quantity = "ModeShape") "Mass-normalised mode shape value [kg^(-1/2)]";
end Units;
