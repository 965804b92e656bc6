# channels of modality joint_effort (from the dataset's channel table)
name: joint_effort
