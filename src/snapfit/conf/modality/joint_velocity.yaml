# channels of modality joint_velocity (from the dataset's channel table)
name: joint_velocity
