within BrakeSqueal;
package UsersGuide "User's Guide"
  class Conventions "Sign conventions and equations"
    annotation (Documentation(info = "<html>
<h4>Frames (thesis eqs. 2.15-2.16)</h4>
<p>Disc: stationary frame (r, theta<sub>S</sub>), theta<sub>S</sub> = 0 at the pin, the disc
turning at Omega &gt; 0 anticlockwise. Modes (n, m, cos | sin), mass-normalised: cosine mode
w = W(r) cos(n theta), sine mode W(r) sin(n theta), n = 0: W(r) (eq. 2.4); tangential surface
motion T(r) sin(n theta), -T(r) cos(n theta), T(r).</p>
<p>Pin: x along the pin towards the disc, y in the sliding direction (the disc's direction of
motion at the contact), z radial; mass-normalised modes (eq. 4.5).</p>
<h4>Disc (eqs. 2.5-2.8, Appendix C)</h4>
<p>M q'' + C q' + K q = f with E = 2 Omega G (skew, gyroscopic), F = diag(omega<sup>2</sup>),
J = -Omega<sup>2</sup> diag(n<sup>2</sup>); mistuning masses add L(t), P(t), S(t) (eqs.
C.5-C.7), written as the inertia forces of the moving point masses.</p>
<h4>Contact (eqs. 4.7-4.17, 5.3-5.5)</h4>
<p>Compression delta = w<sub>d</sub> + u<sub>x</sub> cos(alpha) - u<sub>y</sub> sin(alpha) (positive:
pressed together); P = k<sub>n</sub> delta + c<sub>n</sub> delta'; T = k<sub>t</sub> s + c<sub>t</sub> s'
with the slip s = v<sub>d</sub> - (u<sub>x</sub> sin(alpha) + u<sub>y</sub> cos(alpha)); friction
mu(V) P with V = (Omega r + s') / max(|Omega| r, V<sub>0,min</sub>) (eq. 5.4). Inclination
alpha &gt; 0: leaning, &lt; 0: digging.</p>
<h4>Connectors</h4>
<p>Potential: displacements; flow: forces, positive into the component. At the disc and pin
the flows are the forces acting on the body; at the contact the reactions, so that the
force on the disc is (f<sub>n</sub>, f<sub>t</sub>) = (-P, -(mu P + T)) and on the pin
(-P cos(alpha) + (mu P + T) sin(alpha), P sin(alpha) + (mu P + T) cos(alpha)).</p>
<h4>Friction laws</h4>
<p>Constant (Ch. 4), smoothed Coulomb, Stribeck (eq. 1.5, sgn smoothed), Pilipchuk-Ibrahim
(eq. 1.6), thesis law (eq. 5.5; defaults Fig. 5.3-5.4).</p>
</html>"));
  end Conventions;

  class References "References"
    annotation (Documentation(info = "<html><p>Development of validated models for brake squeal
predictions, PhD thesis, Imperial College London (the project's reference text:
<code>../shared/reference/brake-squeal-thesis.txt</code>). Chapters 2 (rotating disc), 3
(modal models), 4 (pin-on-disc linear model, eq. 4.18), 5 (nonlinear model, eq. 5.3,
friction law eq. 5.5), Appendix C (mistuning masses).</p></html>"));
  end References;

  class Verification "What is verified"
    annotation (Documentation(info = "<html><p>The project's tests compile and simulate the
examples with rumoca and compare them with the Python components on the same data (free
modal frequencies, linear impulse response, nonlinear build-up); see modelica/README.md.</p></html>"));
  end Verification;
  annotation (DocumentationClass = true);
end UsersGuide;
