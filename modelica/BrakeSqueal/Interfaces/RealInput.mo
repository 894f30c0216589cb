within BrakeSqueal.Interfaces;
connector RealInput = input Real "Real input signal (as Modelica.Blocks.Interfaces.RealInput)";
