# only comments

   
# 0 0 0 0 0
