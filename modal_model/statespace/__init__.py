"""The state space: the model, its outputs and ports, section torques, the exact dynamic-stiffness reference,
reduction, projection, and the ZOH stepper the FMU runtime shares (numpy only: nothing here imports scipy at
package level)."""
