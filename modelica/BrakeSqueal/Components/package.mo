within BrakeSqueal;
package Components "Disc, pin, line contact and friction laws"
  annotation (Documentation(info = "<html><p>The rotating modal disc (eqs. 2.5-2.8, Appendix C),
the modal pin (eq. 4.5), the line contact of N<sub>c</sub> nodes (eqs. 4.7-4.17, 5.4) and the
friction laws. Mode shapes enter as data at the connector points (exported from the Python
package, <code>brakesqueal export-modelica</code>).</p></html>"));
end Components;
