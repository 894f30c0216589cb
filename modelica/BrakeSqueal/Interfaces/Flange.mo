within BrakeSqueal.Interfaces;
connector Flange "One-dimensional translational flange (position and force), as Modelica.Mechanics.Translational.Interfaces.Flange"
  BrakeSqueal.Units.SI.Position s "Absolute position of the flange";
  flow BrakeSqueal.Units.SI.Force f "Cut force, positive into the component";
end Flange;
