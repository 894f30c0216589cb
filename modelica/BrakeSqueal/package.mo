within ;
package BrakeSqueal "Pin-on-disc brake-squeal models: rotating modal disc, modal pin, line contact with friction"
  annotation (
    version = "0.1.0",
    Documentation(info = "<html>
<p>Modelica implementation of the pin-on-disc brake-squeal models of the thesis
<em>Development of validated models for brake squeal predictions</em> (Imperial College):
a rotating, optionally mass-mistuned modal disc (Ch. 2-3, Appendix C), a modal pin
(Sec. 4.2.2), a line contact of N<sub>c</sub> spring-damper nodes with inclination and a
velocity-dependent friction law (eqs. 4.7-4.17, 5.3-5.5). The same models exist in the Python
package <code>brakesqueal</code>; the tests cross-check the two on the same data.</p>
<p>Self-contained: no Modelica Standard Library is used; the unit types of
<a href=\"modelica://BrakeSqueal.Units\">BrakeSqueal.Units</a> are named as in
<code>Modelica.Units</code>. See the <a href=\"modelica://BrakeSqueal.UsersGuide\">UsersGuide</a>.</p>
</html>"));
end BrakeSqueal;
