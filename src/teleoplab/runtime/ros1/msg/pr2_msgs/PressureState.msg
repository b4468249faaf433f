Header header
int16[] l_finger_tip
int16[] r_finger_tip
