within BrakeSqueal;
package Sensors "Laser vibrometer"
end Sensors;
