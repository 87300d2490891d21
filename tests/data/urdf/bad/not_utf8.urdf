<?xml version="1.0"?>
<!-- defect: the bytes after this line are not UTF-8 -->
<robot name="r"><link name="ÿþ"/></robot>
