this is not XML { [ < 
