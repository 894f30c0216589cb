within BrakeSqueal.Examples;
package BaseClasses "The pin-on-disc rig the examples extend"
end BaseClasses;
