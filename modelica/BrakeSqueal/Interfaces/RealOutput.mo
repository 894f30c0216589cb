within BrakeSqueal.Interfaces;
connector RealOutput = output Real "Real output signal (as Modelica.Blocks.Interfaces.RealOutput)";
