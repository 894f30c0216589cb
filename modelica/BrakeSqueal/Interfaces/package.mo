within BrakeSqueal;
package Interfaces "Connectors and partial models"
  annotation (Documentation(info = "<html><p>Connectors of the contact points (potential:
displacements, flow: forces), the load flange, signal connectors, the partial friction law
and the partial modal body.</p></html>"));
end Interfaces;
